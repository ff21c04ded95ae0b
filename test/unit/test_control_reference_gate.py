"""ReferenceGate: references only while MRS says flying normally under the expected tracker; repeated refusals trip
motion off once, with a reason."""

import pytest

from perception_formation.control.reference_gate import (
    HOLD_NO_DIAGNOSTICS,
    HOLD_NOT_FLYING,
    HOLD_STALE,
    HOLD_TRACKER,
    MOTION_OFF,
    ReferenceGate,
)


def test_holds_until_fresh_diagnostics_say_flying_normally_under_the_expected_tracker():
    gate = ReferenceGate("MpcTracker", diagnostics_timeout=1.0)
    assert gate.hold_reason(0.0).startswith(HOLD_NO_DIAGNOSTICS)
    gate.on_diagnostics(False, "NullTracker", 1.0)
    assert gate.hold_reason(1.1).startswith(HOLD_NOT_FLYING) and "NullTracker" in gate.hold_reason(1.1)
    gate.on_diagnostics(True, "LineTracker", 2.0)
    reason = gate.hold_reason(2.1)
    assert reason.startswith(HOLD_TRACKER) and "LineTracker" in reason and "MpcTracker" in reason
    gate.on_diagnostics(True, "MpcTracker", 3.0)
    assert gate.hold_reason(3.0) == "" and gate.hold_reason(4.0) == ""
    stale = gate.hold_reason(4.01)
    assert stale.startswith(HOLD_STALE) and "1.00 s" in stale


def test_refusals_in_a_row_trip_once_and_a_success_resets_the_count():
    gate = ReferenceGate(max_refusals=3)
    assert gate.on_answer(False, "a") == "" and gate.on_answer(False, "b") == ""
    assert gate.on_answer(True, "reference set") == ""
    assert gate.consecutive_refusals == 0
    assert gate.on_answer(False, "c") == "" and gate.on_answer(False, "d") == ""
    tripped = gate.on_answer(False, "the point is outside of the safety area!")
    assert tripped.startswith(MOTION_OFF) and "3 references in a row" in tripped and "safety area" in tripped
    assert gate.consecutive_refusals == 0 and gate.last_refusal.endswith("safety area!")
    assert gate.on_answer(False, "e") == ""  # the count starts again


@pytest.mark.parametrize(
    "kwargs",
    [dict(expected_tracker=""), dict(diagnostics_timeout=0.0), dict(max_refusals=0), dict(max_refusals=2.5)],
)
def test_bad_settings_are_refused(kwargs):
    with pytest.raises(ValueError):
        ReferenceGate(**kwargs)
