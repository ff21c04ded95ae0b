"""The coverage search mode of the FormationController: built from the MotionOptimizer's parameters, a goal on the
own path with no slot, the reference through the safety filter, recompute on drone loss, bad parameters refused."""

import numpy as np
import pytest

from perception_formation.control import motion_modes
from perception_formation.control.commander_keys import DroneState, format_state_table
from perception_formation.control.neighbour_obstacles import NeighbourObstacle
from perception_formation.nodelets.motion_optimizer_params import PARAMS, build_controller
from perception_formation.params import ParamError, dict_lookup, load

NS = "/uav1/motion_optimizer"
TEAM = ["uav1", "uav2", "uav3"]


def _full(name):
    return "%s/%s" % (NS, name)


def _controller(name="uav1", **given):
    values = load(PARAMS, dict_lookup({_full(k.replace("__", "/")): v for k, v in given.items()}), _full)
    return build_controller(values, name, TEAM, _full)


def _searching(ctrl, center=(0.0, 0.0), radius=6.0):
    modes = ctrl.modes
    modes.set_search_circle(radius=radius, center=center)
    modes.set_flag("automatic", True)
    modes.set_flag("motion", True)
    assert modes.mode == motion_modes.SEARCHING


def test_coverage_is_the_default_and_circle_has_no_coverage():
    assert _controller().coverage is not None
    assert _controller(search_mode="circle").coverage is None


def test_coverage_tick_follows_the_own_path_without_a_slot():
    ctrl = _controller(search_mode="coverage", search_circle__linear_speed=0.444)
    _searching(ctrl)
    own = np.array([0.0, 0.0, 5.0])
    others = [NeighbourObstacle("uav2", (-6, 0)), NeighbourObstacle("uav3", (6, 0))]
    first = ctrl.tick(own, [], None, [], 0.2, obstacles=others)
    assert first.slot_index == -1 and first.reference is not None
    assert ctrl.coverage.names == tuple(TEAM) and ctrl.coverage.fraction > 0.0
    # uav1's part is the lowest band of the disc: its goal moves down towards it at the transit speed (1.5 m/s,
    # 5 ticks stay within the 3 m lookahead)...
    assert ctrl.coverage.transit_speed == pytest.approx(1.5)
    goals = [ctrl.tick(own, [], None, [], 0.2, obstacles=others).goal_point for _ in range(5)]
    assert goals[-1][1] < goals[0][1] < 0.0
    assert np.linalg.norm(goals[-1] - goals[-2]) == pytest.approx(1.5 * 0.2, abs=1e-6)
    # ... and along its lane at the search speed, the drone on its goal
    for _ in range(40):
        on_goal = np.array([*ctrl.coverage.path.point_at(ctrl.coverage.progress), 5.0])
        ctrl.tick(on_goal, [], None, [], 0.2, obstacles=others)
    assert ctrl.coverage.progress > ctrl.coverage.path.cumulative[1]  # past the transit
    steps = []
    for _ in range(3):
        on_goal = np.array([*ctrl.coverage.path.point_at(ctrl.coverage.progress), 5.0])
        steps.append(ctrl.tick(on_goal, [], None, [], 0.2, obstacles=others).goal_point)
    assert np.linalg.norm(steps[2] - steps[1]) == pytest.approx(0.444 * 0.2, abs=1e-6)


def test_coverage_reference_is_filtered_into_the_safety_area():
    polygon = [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]]
    ctrl = _controller(search_mode="coverage", safety_area__polygon=polygon, safety_area__margin=0.5)
    _searching(ctrl, radius=6.0)
    own = np.array([2.4, -2.4, 5.0])
    for _ in range(50):
        res = ctrl.tick(own, [], None, [], 0.2, obstacles=[])
        assert res.reference is not None
        assert ctrl.safety_filter.area.admissible_xy(res.reference[0], res.reference[1], 0.5 - 1e-6)
        own = np.array([res.reference[0], res.reference[1], 5.0])
    # the region is clipped to the inset area: 5 m x 5 m of 0.5 m cells
    assert ctrl.coverage.region.area_m2 == pytest.approx(25.0)


def test_losing_a_drone_recomputes_the_plan():
    ctrl = _controller(search_mode="coverage", lost_timeout=5.0)
    _searching(ctrl)
    own = np.array([0.0, 0.0, 5.0])
    ctrl.tick(own, [], None, [], 0.2, obstacles=[NeighbourObstacle("uav2", (-6, 0)), NeighbourObstacle("uav3", (6, 0))])
    before, epoch = len(ctrl.coverage.own_part()), ctrl.coverage.epoch
    stale = [NeighbourObstacle("uav2", (-6, 0), age=6.0), NeighbourObstacle("uav3", (6, 0))]
    ctrl.tick(own, [], None, [], 0.2, obstacles=stale)
    assert ctrl.coverage.names == ("uav1", "uav3") and ctrl.coverage.epoch == epoch + 1
    assert len(ctrl.coverage.own_part()) > before


def test_recording_holds_without_a_region_and_manual_mode_does_not_advance():
    ctrl = _controller(search_mode="coverage")
    ctrl.modes.set_flag("record", True)
    res = ctrl.tick(np.array([1.0, 2.0, 5.0]), [], None, [], 0.2, obstacles=[])
    assert np.allclose(res.goal_point, [1.0, 2.0]) and ctrl.coverage.region is None
    ctrl.modes.set_flag("record", False)
    goals = [ctrl.tick(np.array([1.0, 2.0, 5.0]), [], None, [], 0.2, obstacles=[]).goal_point for _ in range(3)]
    assert np.allclose(goals[0], goals[-1])  # automatic off: the goal point stays at the path's start


@pytest.mark.parametrize(
    "key, value, named",
    [
        ("search_mode", "spiral", "search_mode"),
        ("coverage/overlap", 1.0, "coverage/overlap"),
        ("coverage/threshold", 0.0, "coverage/threshold"),
        ("coverage/polygon", [[0, 0], [1, 1]], "coverage/polygon"),
        ("coverage/edge_margin", 3.0, "coverage"),
        ("heading_mode", "face_centroid", "search_mode"),
    ],
)
def test_bad_coverage_parameters_are_refused_naming_them(key, value, named):
    given = {"search_mode": "coverage", key.replace("/", "__"): value}
    with pytest.raises(ParamError) as err:
        _controller(**given)
    assert _full(named) in str(err.value)


def test_commander_table_shows_coverage():
    states = {
        "uav1": DroneState(0, True, True, False, True, 6.0, (0.0, 0.0), -1, 0.876),
        "uav2": DroneState(0, True, True, False, True, 6.0, (0.0, 0.0), -1),
    }
    lines = format_state_table(["uav1", "uav2"], states, own="uav1").splitlines()
    assert lines[0].split()[-1] == "cov"
    assert lines[1].split()[-1] == "87%" and lines[2].split()[-1] == "-"
    assert all(len(line) < 80 for line in lines)
