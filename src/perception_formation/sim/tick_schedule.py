"""When a drone's next control tick is due, from the stamps of its answers (the control lockstep, ROS-free).

nodelets.control_lockstep holds the free-running clock until each drone's control tick has answered. A sim-time
timer fires at the first clock value at or after each multiple of its period, and its answer is stamped when it is
published, up to the thread's lateness after that. The period is learnt from the answers' stamps, so the simulator
needs no copy of the drones' control rate: the mean of the last gaps (a tick skipped, e.g. without odometry, gives
twice the period and is left out). Taking a period too short would hold the clock before the tick it waits for is
due, until the timeout: the mean over MIN_GAPS or more gaps errs by at most the lateness' spread over MIN_GAPS, and
the clock may run SLACK_STEPS physics steps past the predicted tick, which covers a spread of up to 80 ms.
An answer stamped far ahead of the simulator's clock (a node on wall time, a clock of its own) is refused: taken as
the newest, it would make every later answer look old and the clock would stop waiting for the drone.
"""

import collections

#: Answers further apart than this [s] are not taken for one period (a pause, a restart).
MAX_PERIOD = 2.0
#: Gaps between answers the period is the mean of, and the fewest before the schedule holds the clock.
GAPS = 8
MIN_GAPS = 4
#: Physics steps the clock may run past the predicted tick before it waits for the answer.
SLACK_STEPS = 2
#: Periods (MAX_PERIOD while none is learnt) an answer may be stamped ahead of the simulator's clock.
MAX_AHEAD_PERIODS = 3


class TickSchedule:
    """One drone's answers: the newest stamp and the period learnt from consecutive stamps."""

    def __init__(self):
        self.last = None
        self.stalled = False
        self._gaps = collections.deque(maxlen=GAPS)

    @property
    def period(self):
        """The mean gap, skipped ticks (more than 1.5 times the median) left out; None before MIN_GAPS gaps."""
        if len(self._gaps) < MIN_GAPS:
            return None
        median = sorted(self._gaps)[len(self._gaps) // 2]
        regular = [g for g in self._gaps if g <= 1.5 * median]
        return sum(regular) / len(regular)

    def too_far_ahead(self, stamp, clock):
        """True when an answer stamped `stamp` [s] lies more than MAX_AHEAD_PERIODS periods past `clock` [s], the
        simulator's clock: not to be recorded (a drone stamps its tick with the clock it was sent, never ahead)."""
        return stamp > clock + MAX_AHEAD_PERIODS * (self.period or MAX_PERIOD)

    def answered(self, stamp):
        """Record an answer stamped `stamp` [s]; False (ignored) when it is not newer than the last."""
        if self.last is not None and stamp <= self.last:
            return False
        if self.last is not None and stamp - self.last <= MAX_PERIOD:
            self._gaps.append(stamp - self.last)
        self.last = float(stamp)
        self.stalled = False
        return True

    def blocks(self, clock, step):
        """True when publishing `clock` [s] would run more than SLACK_STEPS physics steps of `step` [s] past the
        next tick without its answer."""
        period = self.period
        if self.stalled or period is None:
            return False
        return clock > self.last + period + SLACK_STEPS * step + 1e-6

    def due(self):
        """An answer stamped after this [s] is the next tick's (half a period: robust to a step of jitter)."""
        return self.last + 0.5 * self.period
