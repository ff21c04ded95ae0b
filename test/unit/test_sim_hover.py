"""control_manager/hover of the stub simulator: the active tracker stops where it is, as MRS's does."""

import os

import numpy as np

from perception_formation.safety_area import SafetyArea
from perception_formation.sim import control_interface as ci
from perception_formation.sim.flight import FLYING, LANDED, LANDING, TAKING_OFF
from perception_formation.sim.simulation import Simulation
from perception_formation.sim.world import load_world

WORLD = load_world(os.path.join(os.path.dirname(__file__), "..", "..", "config", "worlds", "test_4.yaml"))
AREA = SafetyArea([[-30, -30], [30, -30], [30, 30], [-30, 30]], 0.5, 10.0)


def _run(sim, seconds):
    for _ in range(int(round(seconds / sim.dt))):
        sim.step()


def test_hover_answers_per_flight_state():
    c = ci.ControlInterface("uav1", "1.0", AREA, [0.0, 0.0, 0.0])
    ok, msg, goal, heading = c.hover(FLYING, [1.0, 2.0, 3.0], 0.7)
    assert (ok, msg) == (True, "hover initiated") and np.allclose(goal, [1.0, 2.0, 3.0]) and heading == 0.7
    for state, tracker in ((LANDED, "NullTracker"), (TAKING_OFF, "LandoffTracker"), (LANDING, "LandoffTracker")):
        ok, msg, goal, heading = c.hover(state, [1.0, 2.0, 3.0], 0.7)
        assert not ok and goal is None and heading is None
        assert msg == "the tracker '%s' does not implement the 'hover()' function!" % tracker


def test_hover_stops_a_drone_on_its_way_and_holds_there():
    sim = Simulation(WORLD, ["uav1", "uav2"])
    assert not sim.hover("uav1")[0]  # on the ground
    for name in ("uav1", "uav2"):
        sim.takeoff(name)
    _run(sim, 4.0)
    body = sim.by_name["uav1"].body
    start = body.position.copy()
    assert sim.reference("uav1", "", start + [10.0, 0.0, 0.0], 0.0) == (True, "reference set")
    _run(sim, 2.0)
    moving_at = body.position.copy()
    assert np.linalg.norm(body.velocity[:2]) > 0.5 and moving_at[0] - start[0] > 0.5
    assert sim.hover("uav1") == (True, "hover initiated")
    _run(sim, 8.0)
    held = body.position.copy()
    assert np.linalg.norm(body.velocity) < 0.01
    # held where the hover was asked for (within the braking distance), far from the old goal
    assert np.linalg.norm(held - moving_at) < 1.5 and start[0] + 10.0 - held[0] > 5.0
    _run(sim, 5.0)
    assert np.allclose(body.position, held, atol=1e-3)
    assert np.allclose(sim.by_name["uav2"].body.goal, sim.by_name["uav2"].body.position, atol=0.05)  # untouched
