"""Modes, commands, searching circle and the per-tick decision (control.motion_modes, search_circle,
formation_controller)."""

import math

import numpy as np
import pytest

from perception_formation.control import motion_modes as mm
from perception_formation.control.formation_controller import FormationController, FormationTarget, Neighbour
from perception_formation.control.neighbour_obstacles import NeighbourObstacle
from perception_formation.control.optimizer import FormationOptimizer
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.control.search_circle import SearchCircle, circular_mean, wrap_phase
from perception_formation.safety_area import SafetyArea

AREA = SafetyArea([(-100, -100), (100, -100), (100, 100), (-100, 100)], 0.5, 10.0)
UAVS = ["uav1", "uav2", "uav3"]


# -- modes and commands ---------------------------------------------------------------------------------------
def test_initial_state_is_the_originals():
    m = mm.MotionModes()
    assert m.mode == mm.SEARCHING
    assert (m.motion_enabled, m.ignore_detections, m.recording, m.automatic) == (False, True, False, False)
    np.testing.assert_array_equal(m.search_center, [0.0, 0.0])
    assert m.search_radius == 2.0


def test_explicit_setters_are_idempotent_and_toggles_toggle():
    m = mm.MotionModes()
    assert m.set_mode(mm.FORM_FORMATION)[0] and m.set_mode(mm.FORM_FORMATION)[0]
    assert m.mode == mm.FORM_FORMATION
    m.toggle_mode()
    assert m.mode == mm.SEARCHING
    for flag in mm.FLAGS:
        m.set_flag(flag, True)
        m.set_flag(flag, True)
        assert m.flags[flag]
        m.toggle_flag(flag)
        assert not m.flags[flag]
    assert not m.set_mode(7)[0]
    assert not m.set_flag("fly", True)[0]


def test_radius_steps_stay_within_bounds():
    m = mm.MotionModes(search_radius=2.0, min_radius=1.0, max_radius=20.0)
    assert m.change_radius(-1)[0] and m.search_radius == 1.0
    ok, msg = m.change_radius(-1)
    assert not ok and m.search_radius == 1.0 and "refused" in msg
    for _ in range(25):
        m.change_radius(+1)
    assert m.search_radius == 20.0


def test_center_moves_by_one_metre_and_explicit_circle_is_validated():
    m = mm.MotionModes()
    m.move_center(1, 0)
    m.move_center(0, -1)
    np.testing.assert_allclose(m.search_center, [1.0, -1.0])
    assert not m.set_search_circle(radius=0.5)[0]
    assert not m.set_search_circle(center=(float("nan"), 0.0))[0]
    assert not m.set_search_circle(radius=25.0, center=(3.0, 3.0))[0]
    np.testing.assert_allclose(m.search_center, [1.0, -1.0])  # refused call changed nothing
    assert m.set_search_circle(radius=5.0, center=(3.0, 4.0))[0]
    assert m.search_radius == 5.0 and list(m.search_center) == [3.0, 4.0]


def test_record_centroid_only_while_recording():
    m = mm.MotionModes()
    assert not m.record_centroid([(2.0, 0.0), (4.0, 2.0)])
    m.set_flag("record", True)
    assert m.record_centroid([(2.0, 0.0), (4.0, 2.0)])
    np.testing.assert_allclose(m.search_center, [3.0, 1.0])


def test_key_changes_with_every_state_change():
    m = mm.MotionModes()
    keys = {m.key()}
    for change in (
        lambda: m.toggle_mode(),
        lambda: m.toggle_flag("motion"),
        lambda: m.move_center(1, 0),
        lambda: m.change_radius(1),
    ):
        change()
        keys.add(m.key())
    assert len(keys) == 5
    assert "form_formation" in m.describe() and "motion=on" in m.describe()


# -- searching circle -----------------------------------------------------------------------------------------
def test_circular_mean_has_no_wraparound_jump():
    assert circular_mean([0.1, 2 * math.pi - 0.1]) == pytest.approx(0.0, abs=1e-12)
    assert circular_mean([math.pi / 2, math.pi]) == pytest.approx(3 * math.pi / 4)
    assert wrap_phase(-0.5) == pytest.approx(2 * math.pi - 0.5)


def test_constant_linear_speed_for_any_radius():
    circle = SearchCircle(linear_speed=0.222)
    for radius in (1.0, 2.0, 10.0):
        p0 = circle.virtual_point((0, 0), radius, 0.3)
        p1 = circle.virtual_point((0, 0), radius, circle.advance(0.3, radius, 0.2))
        # chord ~ arc for small angles
        assert np.linalg.norm(p1 - p0) == pytest.approx(0.222 * 0.2, rel=1e-3)


def test_synchronised_drones_advance_together_and_manual_mode_does_not_advance():
    circle = SearchCircle(linear_speed=0.222)
    phases = [0.0, 0.05, 6.25]
    for _ in range(100):
        phases = [
            circle.agree(p, [(q, 0.0) for k, q in enumerate(phases) if k != i], 2.0, 0.2, True)
            for i, p in enumerate(phases)
        ]
    assert max(phases) - min(phases) < 1e-9
    manual = circle.agree(1.0, [], 2.0, 0.2, automatic=False)
    assert manual == pytest.approx(1.0)  # a lone drone does not advance in manual mode (original defect 6.1.8)
    # one tick of 0.2 s at 0.222 m/s on R = 2 advances the phase by 0.0222 rad
    assert circle.agree(0.0, [], 2.0, 0.2, True) == pytest.approx(0.0222)


# -- the tick ---------------------------------------------------------------------------------------------------
def make_controller(name="uav1", **kwargs):
    return FormationController(name, UAVS, FormationOptimizer(), SafetyFilter(AREA, 1.5, 3.0), **kwargs)


def test_form_formation_goes_to_own_slot_on_the_goal_circle():
    ctrl = make_controller()
    ctrl.modes.set_mode(mm.FORM_FORMATION)
    goal = FormationTarget((10.0, 0.0, 0.0), 4.0)
    res = ctrl.tick((14.0, 0.5, 5.0), [Neighbour("uav2", (8.0, 4.0)), Neighbour("uav3", (8.0, -4.0))], goal, [], 0.2)
    assert res.slot_index == 0
    np.testing.assert_allclose(res.slot_position, (14.0, 0.0))
    assert res.reference[2] == 5.0 and res.formation_radius == 4.0
    assert res.term_names[0] == "smoothness" and res.cost == pytest.approx(sum(res.term_values))


def test_form_formation_without_goal_holds_where_the_goal_was_lost():
    ctrl = make_controller()
    ctrl.modes.set_mode(mm.FORM_FORMATION)
    r1 = ctrl.tick((1.0, 2.0, 5.0), [], None, [], 0.2)
    r2 = ctrl.tick((1.3, 2.1, 5.0), [], None, [], 0.2)
    assert r1.holding and r2.holding
    np.testing.assert_allclose(r2.goal_point, (1.0, 2.0))


def test_searching_uses_the_virtual_point_and_ignore_off_flies_over_detections():
    ctrl = make_controller(search_formation_radius=4.0)
    ctrl.modes.set_search_circle(radius=2.0, center=(0.0, 0.0))
    res = ctrl.tick((6.0, 0.0, 5.0), [], None, [(1.0, 1.0, 0.0), (3.0, 1.0, 0.0)], 0.2)
    # phase 0: virtual point (2, 0); slot 0 is 4 m further in x; ignore on: detections are ignored
    np.testing.assert_allclose(res.goal_point, (6.0, 0.0))
    ctrl.modes.set_flag("ignore", False)
    res = ctrl.tick((6.0, 0.0, 5.0), [], None, [(1.0, 1.0, 0.0), (3.0, 1.0, 0.0)], 0.2)
    np.testing.assert_allclose(res.goal_point, (2.0, 1.0))
    res = ctrl.tick((6.0, 0.0, 5.0), [], None, [], 0.2)
    np.testing.assert_allclose(res.goal_point, (6.0, 0.0))


def test_automatic_search_moves_the_phase_and_claims_carry_it():
    ctrl = make_controller()
    ctrl.modes.set_flag("automatic", True)
    ctrl.tick((6.0, 0.0, 5.0), [], None, [], 0.2)
    assert ctrl.search_phase == pytest.approx(0.222 * 0.2 / 2.0)


def test_recording_centres_the_circle_on_the_drones():
    ctrl = make_controller()
    ctrl.modes.set_flag("record", True)
    ctrl.tick((0.0, 0.0, 5.0), [Neighbour("uav2", (3.0, 0.0)), Neighbour("uav3", (0.0, 3.0))], None, [], 0.2)
    np.testing.assert_allclose(ctrl.modes.search_center, (1.0, 1.0))


def test_every_drone_gets_a_distinct_slot_in_closed_loop_and_keeps_the_safety_distance():
    ctrls = {n: make_controller(n) for n in UAVS}
    for c in ctrls.values():
        c.modes.set_mode(mm.FORM_FORMATION)
    pos = {"uav1": np.array([0.0, 0.0]), "uav2": np.array([2.0, 0.0]), "uav3": np.array([4.0, 0.0])}
    goal = FormationTarget((10.0, 5.0, 0.0), 4.0)
    min_dist = math.inf
    for _ in range(150):
        results = {}
        for n, c in ctrls.items():
            nbs = [Neighbour(o, pos[o], ctrls[o].slot_index) for o in UAVS if o != n]
            results[n] = c.tick((pos[n][0], pos[n][1], 5.0), nbs, goal, [], 0.2)
        pos = {n: r.reference[:2] for n, r in results.items()}
        d = [np.linalg.norm(pos[a] - pos[b]) for a in UAVS for b in UAVS if a < b]
        min_dist = min(min_dist, min(d))
    assert sorted(r.slot_index for r in results.values()) == [0, 1, 2]
    for n in UAVS:
        assert np.linalg.norm(pos[n] - [10.0, 5.0]) == pytest.approx(4.0, abs=0.1)
    assert min_dist >= 1.5


def _step_towards_east(obstacles, neighbours=()):
    """uav1 at the origin, formation goal 20 m east: the reference of one tick, given the safety filter's obstacles."""
    ctrl = make_controller()
    ctrl.modes.set_mode(mm.FORM_FORMATION)
    return ctrl.tick((0.0, 0.0, 5.0), list(neighbours), FormationTarget((20.0, 0.0, 0.0), 1.0), [], 0.2, (), obstacles)


def _to_segment(point, a, b):
    p, a, b = (np.asarray(v, dtype=float)[:2] for v in (point, a, b))
    d = b - a
    t = 0.0 if not d.any() else min(1.0, max(0.0, float(np.dot(p - a, d) / np.dot(d, d))))
    return float(np.linalg.norm(p - (a + t * d)))


def test_a_neighbours_claim_age_and_intent_limit_the_step():
    free = _step_towards_east([]).reference
    assert 1.6 < free[0] <= 3.0 and abs(free[1]) < 0.2
    # uav2 claimed (6, 4) and was sent to (6, 0): fresh, its capsule (radius 1.5 m) is > 3.8 m from the path.
    fresh = _step_towards_east([NeighbourObstacle("uav2", (6.0, 4.0), (6.0, 0.0), 0.0)])
    np.testing.assert_allclose(fresh.reference, free)
    # The same claim 1.5 s old: radius 1.5 + 2 m/s x 1.5 s = 4.5 m, so the step stops 4.5 m short of (6, 0).
    aged = _step_towards_east([NeighbourObstacle("uav2", (6.0, 4.0), (6.0, 0.0), 1.5)])
    assert 4.5 <= _to_segment(aged.reference, (6.0, 4.0), (6.0, 0.0)) < 4.5 + 1e-3
    assert aged.reference[0] < free[0] - 0.5 and "uav2" in aged.filter_reason
    # Without its intent, the aged disc around (6, 4) is > 4.5 m from the path: no limit.
    no_intent = _step_towards_east([NeighbourObstacle("uav2", (6.0, 4.0), None, 1.5)])
    np.testing.assert_allclose(no_intent.reference, free)


def test_a_silent_neighbour_is_avoided_until_lost_timeout_then_reported_lost():
    free = _step_towards_east([]).reference
    # Claimed at (4, 0) 4 s ago: radius 1.5 + 2 x 4 = 9.5 m covers the drone; moving east comes closer: hold.
    silent = _step_towards_east([NeighbourObstacle("uav2", (4.0, 0.0), None, 4.0)])
    np.testing.assert_allclose(silent.reference, (0.0, 0.0, 5.0), atol=1e-9)
    assert silent.lost_neighbours == []
    # After lost_timeout (5 s) it is dropped, and reported for the warning.
    lost = _step_towards_east([NeighbourObstacle("uav2", (4.0, 0.0), None, 5.5)])
    assert lost.lost_neighbours == ["uav2"]
    np.testing.assert_allclose(lost.reference, free)


def test_without_obstacles_the_neighbours_positions_and_ages_are_the_obstacles():
    res = _step_towards_east(None, [Neighbour("uav2", (6.0, 0.0), age=1.5)])
    assert 4.5 <= _to_segment(res.reference, (6.0, 0.0), (6.0, 0.0)) < 4.5 + 1e-3


def test_face_centroid_heading_points_at_the_formation_centre():
    ctrl = make_controller(heading_mode="face_centroid")
    ctrl.modes.set_mode(mm.FORM_FORMATION)
    res = ctrl.tick((10.0, 4.0, 5.0), [], FormationTarget((10.0, 0.0, 0.0), 4.0), [], 0.2)
    assert res.heading == pytest.approx(-math.pi / 2)
    fixed = make_controller(heading=0.5)
    assert fixed.tick((0.0, 0.0, 5.0), [], None, [], 0.2).heading == 0.5


def test_bad_controller_parameters_are_refused():
    with pytest.raises(ValueError):
        make_controller("uav9")
    with pytest.raises(ValueError):
        make_controller(assignment="auction")
    with pytest.raises(ValueError):
        make_controller(heading_mode="north")
