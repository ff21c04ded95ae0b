"""Closed-loop comparison (control.evaluation): the numbers docs/control.md reports, from a short version.

The simulation is deterministic, so the step scenario and the first forming phase give exactly the figures of
the table (to its printed digits). The bound of issue 15: the default's time to slot is at most 25 % above the
original's (legacy_v2).
"""

import pytest

from perception_formation.control import evaluation as ev
from perception_formation.control.cost import ORIGINAL_WEIGHTS

#: docs/control.md, one drone stepping to a slot 10 m away
STEP = {
    "legacy_v2": dict(time_to_slot_s=5.53, peak_speed_mps=2.00, overshoot_m=0.00, formation_rms_m=0.054),
    "irprop_plus": dict(time_to_slot_s=5.88, peak_speed_mps=2.00, overshoot_m=0.00, formation_rms_m=0.067),
}
#: docs/control.md, three drones from the mission's search end, phase 0 of the lap
FORMING_PHASE_0 = {
    "legacy_v2": dict(time_to_slot_s=2.48, peak_speed_mps=2.00, overshoot_m=0.00, min_separation_m=6.80),
    "irprop_plus": dict(time_to_slot_s=2.91, peak_speed_mps=1.99, overshoot_m=0.00, min_separation_m=6.92),
}


@pytest.fixture(scope="module")
def runs():
    return {
        v: (ev.step_scenario(v, duration=30.0).metrics(), ev.forming_scenario(v, 0.0, duration=30.0).metrics())
        for v in ("legacy_v2", "irprop_plus")
    }


@pytest.mark.parametrize("variant", sorted(STEP))
def test_step_scenario_gives_the_documented_numbers(runs, variant):
    step = runs[variant][0]
    for key, value in STEP[variant].items():
        digits = 0.0005 if key == "formation_rms_m" else 0.005
        assert step[key] == pytest.approx(value, abs=digits + 1e-9), key


@pytest.mark.parametrize("variant", sorted(FORMING_PHASE_0))
def test_forming_scenario_gives_the_documented_numbers(runs, variant):
    forming = runs[variant][1]
    for key, value in FORMING_PHASE_0[variant].items():
        assert forming[key] == pytest.approx(value, abs=0.005 + 1e-9), key


def test_the_default_is_within_a_quarter_of_the_originals_time_to_slot(runs):
    for scenario in (0, 1):
        legacy = runs["legacy_v2"][scenario]["time_to_slot_s"]
        default = runs["irprop_plus"][scenario]["time_to_slot_s"]
        assert default <= 1.25 * legacy


def test_the_original_weights_are_more_than_a_quarter_slower(runs):
    """Why the default changed: with the original smoothness weight 8 the step takes 76 % longer."""
    assert ev.make_controller("uav1", ["uav1"], "irprop_plus").optimizer.weights.smoothness == 2.0
    original = ev.step_scenario("irprop_plus", duration=30.0, weights=ORIGINAL_WEIGHTS).metrics()
    assert original["time_to_slot_s"] == pytest.approx(9.73, abs=0.005 + 1e-9)
    assert original["time_to_slot_s"] > 1.25 * runs["legacy_v2"][0]["time_to_slot_s"]
