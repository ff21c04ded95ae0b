"""The fleet without ROS: camera schedule, faults, collisions and the command answers per drone."""

import os

import numpy as np
import pytest

from perception_formation.sim.flight import FLYING, TAKEOFF_HEIGHT
from perception_formation.sim.simulation import FALSE_POSITIVE_AT, Faults, Simulation
from perception_formation.sim.world import load_world

WORLD = load_world(os.path.join(os.path.dirname(__file__), "..", "..", "config", "worlds", "test_4.yaml"))


def _run(sim, seconds):
    frames = {d.name: 0 for d in sim.drones}
    collisions = []
    for _ in range(int(round(seconds / sim.dt))):
        collisions += sim.step()
        for drone in sim.due_cameras():
            frames[drone.name] += 1
    return frames, collisions


def _airborne(names=("uav1", "uav2", "uav3"), **kw):
    sim = Simulation(WORLD, list(names), **kw)
    for name in names:
        assert sim.takeoff(name) == (True, "taking off")
    _run(sim, 4.0)
    assert all(d.body.state == FLYING for d in sim.drones)
    return sim


def test_drones_take_the_spawns_in_order_and_any_count_works():
    for n in (1, 2, 5):
        names = ["uav%d" % (i + 1) for i in range(n)]
        sim = Simulation(WORLD, names)
        for i, drone in enumerate(sim.drones):
            assert np.allclose(drone.body.position, WORLD.spawns[i])
    with pytest.raises(ValueError, match="spawns"):
        Simulation(WORLD, ["uav%d" % i for i in range(9)])
    with pytest.raises(ValueError):
        Simulation(WORLD, ["uav1", "uav1"])
    with pytest.raises(ValueError, match="constraints"):
        Simulation(WORLD, ["uav1"], constraints="ludicrous")


def test_every_camera_keeps_its_rate_with_staggered_phases():
    sim = Simulation(WORLD, ["uav1", "uav2", "uav3"], camera_rate=30.0)
    frames, _ = _run(sim, 3.0)
    assert all(abs(n - 90) <= 1 for n in frames.values())
    per_step = []
    for _ in range(100):
        sim.step()
        per_step.append(len(sim.due_cameras()))
    assert max(per_step) == 1  # round robin: never two renders in one physics step at these rates


def test_reference_flow_and_refusals():
    sim = Simulation(WORLD, ["uav1", "uav2"])
    ok, msg = sim.reference("uav1", "", [1.0, 1.0, 3.0], 0.0)
    assert not ok and "NullTracker" in msg
    assert sim.goto_relative("uav1", [1.0, 0.0, 0.0, 0.0]) == (False, "not flying")
    sim = _airborne(("uav1", "uav2"))
    assert sim.reference("uav1", "uav1/gps_origin", [2.0, 1.0, 3.0], 0.0) == (True, "reference set")
    assert not sim.reference("uav1", "uav2/gps_origin", [2.0, 1.0, 3.0], 0.0)[0]
    assert sim.goto("uav2", [-6.0, 2.0, 3.0, 1.0]) == (True, "reference set")
    _run(sim, 6.0)
    assert np.allclose(sim.by_name["uav1"].body.position, [2.0, 1.0, 3.0], atol=0.02)
    assert np.allclose(sim.by_name["uav2"].body.position, [-6.0, 2.0, 3.0], atol=0.02)
    assert sim.land("uav1") == (True, "landing")
    _run(sim, 4.0)
    assert sim.by_name["uav1"].body.position[2] == pytest.approx(0.0)


def test_profile_1_5_frames():
    sim = _airborne(("uav1",), profile="1.5")
    assert sim.reference("uav1", "uav1/world_origin", [1.0, 1.0, 3.0], 0.0)[0]
    assert sim.reference("uav1", "uav1/gps_origin", [1.0, 1.0, 3.0], 0.0) == (
        False,
        "the reference could not be transformed",
    )


def test_collision_is_reported_once_when_it_starts():
    sim = _airborne(("uav1", "uav2"), collision_distance=1.0)
    sim.reference("uav2", "", [-0.5, 0.0, TAKEOFF_HEIGHT], 0.0)
    _, collisions = _run(sim, 8.0)
    assert len(collisions) == 1
    a, b, dist = collisions[0]
    assert (a, b) == ("uav1", "uav2") and dist < 1.0


def test_camera_stop_and_drone_fail_faults():
    faults = Faults(camera_stop_uav="uav2", camera_stop_time=5.0, drone_fail_uav="uav3", drone_fail_time=6.0)
    sim = _airborne(faults=faults)
    frames, _ = _run(sim, 3.0)  # t = 4 .. 7
    assert frames["uav1"] == 90
    assert 25 <= frames["uav2"] <= 35  # one second left before it stops at t = 5
    assert 55 <= frames["uav3"] <= 65  # two seconds before the drone dies at t = 6
    dead = sim.by_name["uav3"]
    assert dead.failed and dead.body.position[2] == pytest.approx(0.0)
    ok, msg = sim.reference("uav3", "", [1.0, 1.0, 3.0], 0.0)
    assert not ok
    with pytest.raises(ValueError, match="uav9"):
        Simulation(WORLD, ["uav1"], faults=Faults(drone_fail_uav="uav9"))


def test_false_positive_hangs_in_front_of_one_camera():
    sim = Simulation(
        WORLD, ["uav1", "uav2"], faults=Faults(false_positive_uav="uav2", false_positive_color=(1.0, 0.0, 0.0))
    )
    assert sim.by_name["uav1"].camera_faces == []
    (face,) = sim.by_name["uav2"].camera_faces
    assert np.allclose(face.vertices.mean(axis=0), FALSE_POSITIVE_AT)
    assert face.color == (255.0, 0.0, 0.0)
