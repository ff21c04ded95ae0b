"""The control lockstep's schedule (sim.tick_schedule): when the clock must wait for a drone's control tick."""

import random

from perception_formation.sim.tick_schedule import MAX_AHEAD_PERIODS, MAX_PERIOD, MIN_GAPS, SLACK_STEPS, TickSchedule

STEP = 0.01
PERIOD = 0.2


def fed(stamps):
    schedule = TickSchedule()
    for s in stamps:
        schedule.answered(s)
    return schedule


def test_no_wait_before_the_period_is_known():
    schedule = fed([0.2 * k for k in range(1, MIN_GAPS + 1)])  # MIN_GAPS answers: MIN_GAPS - 1 gaps
    assert schedule.period is None
    assert not schedule.blocks(100.0, STEP)


def test_the_clock_waits_just_past_the_next_tick():
    schedule = fed([PERIOD * k for k in range(1, 11)])
    assert abs(schedule.period - PERIOD) < 1e-9
    last = schedule.last
    assert not schedule.blocks(last + PERIOD + SLACK_STEPS * STEP, STEP)
    assert schedule.blocks(last + PERIOD + (SLACK_STEPS + 1) * STEP, STEP)
    assert abs(schedule.due() - (last + 0.5 * PERIOD)) < 1e-9


def test_a_skipped_tick_does_not_lengthen_the_period():
    stamps = [PERIOD * k for k in range(1, 12) if k != 6]
    assert abs(fed(stamps).period - PERIOD) < 1e-9


def test_late_answers_never_make_the_clock_wait_before_the_tick_it_waits_for_is_due():
    """Ticks fire at multiples of the period and answer up to 40 ms late: the clock value at which the schedule
    first waits always lies past the tick that will answer it (else the clock would hold until the timeout)."""
    rng = random.Random(3)
    for _ in range(200):
        schedule = TickSchedule()
        for k in range(1, 40):
            due = PERIOD * k
            if schedule.period is not None and schedule.last is not None:
                first_wait = schedule.last + schedule.period + (SLACK_STEPS + 1) * STEP
                assert first_wait > due, (k, schedule.last, schedule.period)
            schedule.answered(due + rng.choice([0.0, 0.01, 0.02, 0.03, 0.04]))


def test_old_or_repeated_answers_are_ignored_and_an_answer_ends_a_stall():
    schedule = fed([PERIOD * k for k in range(1, 8)])
    assert not schedule.answered(schedule.last)
    assert not schedule.answered(schedule.last - 0.1)
    schedule.stalled = True
    assert not schedule.blocks(1e6, STEP)
    assert schedule.answered(schedule.last + PERIOD)
    assert not schedule.stalled
    assert schedule.blocks(1e6, STEP)


def test_a_pause_longer_than_max_period_is_no_gap():
    schedule = fed([PERIOD * k for k in range(1, 8)] + [100.0, 100.2])
    assert abs(schedule.period - PERIOD) < 1e-9


def test_an_answer_far_ahead_of_the_clock_is_refused():
    """A claim stamped in wall time (1.7e9 s) while the simulated clock is at 2 s: recorded, it would make every
    later tick look old and the clock would never wait for the drone again."""
    schedule = fed([PERIOD * k for k in range(1, 11)])
    clock = schedule.last + STEP
    assert not schedule.too_far_ahead(clock, clock)
    assert not schedule.too_far_ahead(clock + MAX_AHEAD_PERIODS * PERIOD, clock)
    assert schedule.too_far_ahead(clock + MAX_AHEAD_PERIODS * PERIOD + STEP, clock)
    assert schedule.too_far_ahead(1.7e9, clock)
    # what ControlLockstep does: the refused answer is not recorded, the next tick is still waited for
    last = schedule.last
    for stamp in (1.7e9, last + PERIOD):
        if not schedule.too_far_ahead(stamp, clock):
            assert schedule.answered(stamp)
    assert schedule.last == last + PERIOD
    assert schedule.blocks(schedule.last + PERIOD + (SLACK_STEPS + 1) * STEP, STEP)


def test_before_the_period_is_known_the_limit_is_max_period():
    schedule = fed([PERIOD])
    assert schedule.period is None
    assert not schedule.too_far_ahead(1.0 + MAX_AHEAD_PERIODS * MAX_PERIOD, 1.0)
    assert schedule.too_far_ahead(1.0 + MAX_AHEAD_PERIODS * MAX_PERIOD + STEP, 1.0)
