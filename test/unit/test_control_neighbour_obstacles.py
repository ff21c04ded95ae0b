"""Separation with age and intent (perception_formation.control.neighbour_obstacles), alone and in the filter."""

import math

import numpy as np
import pytest
import safety_oracle as oracle
from hypothesis import given
from hypothesis import strategies as st
from safety_shapes import EXAMPLES, POLYGONS

from perception_formation.control.neighbour_obstacles import NeighbourObstacle, ProtectedCapsule, Separation
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.safety_area import SafetyArea


def test_the_protected_radius_grows_with_the_claims_age():
    sep = Separation(safety_distance=1.5, max_speed=2.0, margin=0.25, lost_timeout=5.0)
    assert sep.radius(0.0) == pytest.approx(1.75)
    assert sep.radius(1.5) == pytest.approx(4.75)


def test_capsules_from_claims_and_plain_positions():
    sep = Separation(1.5, 2.0, 0.0, 3.0)
    caps, lost, invalid = sep.capsules(
        [
            (1.0, 2.0),
            NeighbourObstacle("uav2", (0.0, 0.0), (4.0, 0.0), age=0.5),
            NeighbourObstacle("uav3", (9.0, 9.0), age=3.5),
            NeighbourObstacle("uav4", (0.0, 0.0), (math.inf, 0.0)),
        ]
    )
    assert [c.name for c in caps] == ["neighbour 0", "uav2"] and lost == ["uav3"] and invalid == ["uav4"]
    np.testing.assert_allclose(caps[0].start, caps[0].end)
    np.testing.assert_allclose(caps[1].end, (4.0, 0.0))
    assert caps[1].radius == pytest.approx(2.5)
    assert caps[1].distance(np.array([2.0, 3.0])) == pytest.approx(3.0)


def test_a_path_crossing_a_capsule_stops_before_it():
    cap = ProtectedCapsule("uav2", np.array([5.0, -5.0]), np.array([5.0, 5.0]), 2.0)
    t, name = Separation.step_limit((0.0, 0.0), (10.0, 0.0), [cap])
    assert name == "uav2" and t == pytest.approx(0.3, abs=1e-6) and t < 0.3
    t, name = Separation.step_limit((0.0, 0.0), (0.0, 10.0), [cap])
    assert (t, name) == (1.0, "")


def test_inside_a_capsule_only_moving_away_is_allowed():
    cap = ProtectedCapsule("uav2", np.array([0.0, 0.0]), np.array([4.0, 0.0]), 2.0)
    assert Separation.step_limit((2.0, 1.0), (2.0, 3.0), [cap]) == (1.0, "")
    assert Separation.step_limit((2.0, 1.0), (5.0, 1.0), [cap]) == (1.0, "")  # parallel to the core: not closer
    assert Separation.step_limit((2.0, 1.0), (2.0, 0.5), [cap]) == (0.0, "uav2")
    assert Separation.path_respects((2.0, 1.0), (2.0, 0.5), [cap]) == "uav2"
    assert Separation.path_respects((2.0, 1.0), (2.0, 3.0), [cap]) == ""


def test_a_nearly_tangent_step_from_next_to_a_long_core_does_not_approach_it():
    """Found by a random run: the foot on a 21 m core was off by 4e-15 m, enough to flip the sign of the approach."""
    cap = ProtectedCapsule("uav0", np.array([0.0, 14.000000000000005]), np.array([0.0, -7.0]), 1.0)
    assert Separation.step_limit((1.1920928955078146e-07, -2.0), (0.0, 1.0), [cap]) == (0.0, "uav0")


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(safety_distance=-0.1),
        dict(max_speed=math.nan),
        dict(margin=-1.0),
        dict(lost_timeout=0.0),
        dict(lost_timeout=math.inf),
    ],
)
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(ValueError):
        Separation(**kwargs)


XY = st.tuples(st.floats(-15.0, 15.0), st.floats(-15.0, 15.0))
NEIGHBOURS = st.lists(
    st.builds(
        NeighbourObstacle,
        st.just(""),
        XY,
        st.one_of(st.none(), XY),
        st.floats(0.0, 3.0),
    ),
    min_size=1,
    max_size=4,
).map(lambda nbs: [NeighbourObstacle("uav%d" % k, nb.position, nb.reference, nb.age) for k, nb in enumerate(nbs)])
SEPARATION = st.builds(Separation, st.floats(0.5, 3.0), st.floats(0.0, 3.0), st.floats(0.0, 0.5), st.just(4.0))


def _check_path(start, end, capsules):
    """The oracle's verdict: outside capsules are not entered, inside ones are not approached."""
    for cap in capsules:
        core = (tuple(cap.start), tuple(cap.end))
        here = oracle.segment_segment(start, start, *core)
        nearest = oracle.segment_segment(start, tuple(end), *core)
        if here > cap.radius:
            assert nearest >= cap.radius - 1e-9, (cap.name, start, end)
        else:
            assert nearest >= here - 1e-9, (cap.name, start, end)


@EXAMPLES
@given(SEPARATION, NEIGHBOURS, XY, XY)
def test_a_limited_step_never_enters_a_capsule_nor_approaches_one_it_starts_in(sep, neighbours, start, end):
    capsules, _, _ = sep.capsules(neighbours)
    t, name = sep.step_limit(start, end, capsules)
    assert 0.0 <= t <= 1.0
    a, b = np.array(start), np.array(end)
    point = a + t * (b - a)
    _check_path(start, point, capsules)
    assert sep.path_respects(start, point, capsules) == ""
    if t < 1.0:
        # The limit is tight: the named capsule is touched, or (started inside it) the step would approach it.
        cap = next(c for c in capsules if c.name == name)
        core = (tuple(cap.start), tuple(cap.end))
        here = oracle.segment_segment(start, start, *core)
        if here > cap.radius:
            assert oracle.segment_segment(start, tuple(point), *core) <= cap.radius + 1e-5
        else:
            assert t == 0.0
            # Holding was needed: a tiny step in that direction comes closer (checked where the approach is not
            # too oblique for a finite difference; on the core itself the rule is: not towards the position).
            p, q = np.asarray(core[0]), np.asarray(core[1])
            w = 0.0 if np.allclose(p, q) else np.clip((a - p) @ (q - p) / ((q - p) @ (q - p)), 0.0, 1.0)
            away = a - (p + w * (q - p))
            cos = (b - a) @ away / (np.linalg.norm(b - a) * max(np.linalg.norm(away), 1e-300))
            if here > 1e-9 and cos < -1e-3:
                nudge = a + (1e-4 * here / np.linalg.norm(b - a)) * (b - a)
                assert oracle.segment_segment(tuple(nudge), tuple(nudge), *core) < here
            elif here <= 1e-9:  # on the core (within rounding): heading towards the claimed position, or not away
                assert (b - a) @ (a - p) < 0 or cos <= 1e-9
            else:
                assert cos <= 1e-9


@EXAMPLES
@given(
    POLYGONS,
    SEPARATION,
    NEIGHBOURS,
    st.one_of(st.floats(-120.0, 120.0), st.just(math.nan)),
    st.floats(-120.0, 120.0),
    st.floats(0.1, 40.0),
    st.sampled_from([0.0, 0.5]),
)
def test_the_filter_keeps_area_and_separation_together(shape, sep, neighbours, rx, ry, max_step, margin):
    polygon, start = shape
    area = SafetyArea(polygon, 1.0, 10.0)
    filt = SafetyFilter(area, sep.safety_distance, max_step, margin, sep.max_speed, sep.margin, sep.lost_timeout)
    # Neighbours placed around the start, so that they matter.
    for nb in neighbours:
        nb.position = nb.position + np.asarray(start)
        nb.reference = None if nb.reference is None else nb.reference + np.asarray(start)
    res = filt.filter((rx, ry, 5.0), (start[0], start[1], 5.0), neighbours)
    if not math.isfinite(rx):
        assert not res.accepted
        return
    if oracle.path_clearance(polygon, start, start) < margin + 1e-6:
        return  # from within the margin: covered by test_safety_properties
    assert res.accepted, res.reason
    point = (float(res.point[0]), float(res.point[1]))
    assert all(math.isfinite(c) for c in res.point)
    assert oracle.path_inside(polygon, start, point, margin), (polygon, start, point, res.reason)
    capsules, _, _ = filt.separation.capsules(neighbours)
    _check_path(start, point, capsules)
