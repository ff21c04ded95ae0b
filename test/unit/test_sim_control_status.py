"""What the stub simulator's control_manager/diagnostics says: flying normally, the active tracker, the last refusal
(MRS ControlManagerDiagnostics 1.0.4 fields; the refusal only in the stub's own status)."""

import os

from perception_formation.sim import control_interface as ci
from perception_formation.sim.simulation import Faults, Simulation
from perception_formation.sim.world import load_world

WORLD = load_world(os.path.join(os.path.dirname(__file__), "..", "..", "config", "worlds", "test_4.yaml"))


def _run(sim, seconds):
    for _ in range(int(round(seconds / sim.dt))):
        sim.step()


def test_status_follows_the_flight_life_cycle():
    sim = Simulation(WORLD, ["uav1", "uav2"])
    landed = sim.control_status("uav1")
    assert (landed.motors, landed.flying_normally, landed.active_tracker) == (False, False, "NullTracker")
    assert landed.last_refusal == "" and not landed.have_goal
    sim.takeoff("uav1")
    _run(sim, 0.5)
    climbing = sim.control_status("uav1")
    assert (climbing.motors, climbing.flying_normally, climbing.active_tracker) == (True, False, "LandoffTracker")
    assert climbing.have_goal
    _run(sim, 5.0)
    flying = sim.control_status("uav1")
    assert (flying.motors, flying.flying_normally, flying.active_tracker) == (True, True, "MpcTracker")
    assert not flying.have_goal  # hovering at the takeoff height
    assert sim.control_status("uav2").active_tracker == "NullTracker"


def test_last_refusal_is_the_last_refused_answer():
    sim = Simulation(WORLD, ["uav1"])
    ok, msg = sim.reference("uav1", "", [1.0, 1.0, 3.0], 0.0)
    assert not ok and sim.control_status("uav1").last_refusal == msg == ci.tracker_refusal("NullTracker")
    sim.takeoff("uav1")
    _run(sim, 6.0)
    assert sim.reference("uav1", "", [1.0, 1.0, 3.0], 0.0) == (True, "reference set")
    assert sim.control_status("uav1").last_refusal == msg  # a success keeps the last refusal
    ok, outside = sim.reference("uav1", "", [1e4, 0.0, 3.0], 0.0)
    assert not ok and sim.control_status("uav1").last_refusal == outside == ci.MSG_OUTSIDE


def test_switch_tracker_only_in_flight_and_back_to_mpc_after_landing():
    sim = Simulation(WORLD, ["uav1"])
    assert sim.switch_tracker("uav1", "LineTracker") == (False, "can not switch the tracker, not flying")
    sim.takeoff("uav1")
    _run(sim, 6.0)
    assert sim.switch_tracker("uav1", "NoSuchTracker") == (False, "the tracker 'NoSuchTracker' does not exist")
    assert not sim.switch_tracker("uav1", "NullTracker")[0]
    assert sim.switch_tracker("uav1", "LineTracker") == (True, "switched to LineTracker")
    status = sim.control_status("uav1")
    assert status.active_tracker == "LineTracker" and status.flying_normally
    assert sim.reference("uav1", "", [1.0, 1.0, 3.0], 0.0) == (True, "reference set")  # LineTracker takes it
    sim.land("uav1")
    _run(sim, 8.0)
    assert sim.control_status("uav1").active_tracker == "NullTracker"
    sim.takeoff("uav1")
    _run(sim, 6.0)
    assert sim.control_status("uav1").active_tracker == "MpcTracker"


def test_a_failed_drone_publishes_no_status():
    sim = Simulation(WORLD, ["uav1", "uav2"], faults=Faults(drone_fail_uav="uav2", drone_fail_time=0.5))
    _run(sim, 1.0)
    assert sim.control_status("uav2") is None and sim.control_status("uav1") is not None
