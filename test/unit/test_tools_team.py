"""The mission's view of the team: when the drones agree on the centroid, how many objects they know, slot errors."""

from types import SimpleNamespace as NS

import pytest

from perception_formation.tools.team import AGREEMENT_RADIUS_M, TeamView


def estimate(x, y, n=3, valid=True, spread=0.0):
    return NS(position=NS(x=x, y=y, z=0.0), num_objects=n, valid=valid, spread_radius=spread)


def odometry(x, y, z):
    return NS(pose=NS(pose=NS(position=NS(x=x, y=y, z=z))))


def claim(index, x=0.0, y=0.0):
    return NS(slot_index=index, slot_position=NS(x=x, y=y, z=3.0))


def test_agreement_needs_every_drone_valid_and_close_to_the_mean():
    team = TeamView(["a", "b"])
    team.on_estimate("a", estimate(1.0, 2.0, n=3))
    assert team.agreed_estimate() is None  # b has no estimate yet
    team.on_estimate("b", estimate(1.2, 2.0, n=2, valid=False))
    assert team.agreed_estimate() is None
    team.on_estimate("b", estimate(1.2, 2.0, n=2))
    centre, n = team.agreed_estimate()
    assert centre.tolist() == pytest.approx([1.1, 2.0]) and n == 2
    # Each lies 0.3 m + 1 mm from the mean: no agreement.
    team.on_estimate("b", estimate(1.0 + 2 * (AGREEMENT_RADIUS_M + 0.001), 2.0))
    assert team.agreed_estimate() is None


def test_objects_known_is_the_smallest_valid_count():
    team = TeamView(["a", "b", "c"])
    team.on_estimate("a", estimate(0, 0, n=4))
    team.on_estimate("b", estimate(0, 0, n=3))
    assert team.objects_known() == 0  # c has none
    team.on_estimate("c", estimate(0, 0, n=5))
    assert team.objects_known() == 3
    team.on_estimate("c", estimate(0, 0, n=5, valid=False))
    assert team.objects_known() == 0


def test_slot_errors_are_horizontal_and_need_a_claimed_slot():
    team = TeamView(["a", "b"])
    assert team.missing_odometry() == ["a", "b"]
    team.on_odometry("a", odometry(3.0, 4.0, 9.0))
    team.on_odometry("b", odometry(1.0, 1.0, 2.5))
    assert team.missing_odometry() == [] and sorted(team.heights()) == [2.5, 9.0]
    team.on_claim("a", claim(0))
    team.on_claim("b", claim(-1))
    errors = team.slot_errors()
    assert errors["a"] == pytest.approx(5.0) and errors["b"] is None
    assert not team.all_in_slots(0.5)
    team.on_claim("b", claim(1, 1.0, 1.3))
    team.on_odometry("a", odometry(0.2, -0.2, 3.0))
    assert team.all_in_slots(0.5) and not team.all_in_slots(0.29)
    assert team.progress() == "objects[-,-] slot distance a:0.28m b:0.30m"


def test_a_drone_whose_stack_falls_silent_is_reported_dead_once_with_the_time_last_heard():
    clock = NS(t=10.0)
    team = TeamView(["a", "b", "c"], clock=lambda: clock.t)
    team.on_claim("a", claim(0))
    team.on_estimate("b", estimate(1.0, 2.0))
    clock.t = 12.0
    team.on_claim("a", claim(0))
    assert team.newly_dead(silence=3.0) == []  # b silent 2 s, c never heard (not started is not dead)
    clock.t = 13.5
    assert team.newly_dead(silence=3.0) == [("b", 10.0)]
    assert team.newly_dead(silence=3.0) == []  # reported once
    assert "b died at t=10.0 s" in team.progress() and "a died" not in team.progress()
    team.on_estimate("b", estimate(1.0, 2.0))  # heard again: alive again
    assert team.newly_dead(silence=3.0) == [] and team.died() == {}


MAP = [("red", 4.0, 4.0), ("blue", 6.0, 4.0), ("red", 5.0, 7.0)]


def shifted_estimate(offset, objects=MAP, centre=(5.0, 5.0)):
    """A drone's estimate and map in its own frame, `offset` [m] off the reference frame."""
    objs = [NS(color=c, position=NS(x=x + offset[0], y=y + offset[1], z=0.0), confirmed=True) for c, x, y in objects]
    est = estimate(centre[0] + offset[0], centre[1] + offset[1], n=len(objects))
    est.objects = objs
    return est


def test_with_alignment_the_estimates_agree_in_the_reference_frame_and_the_centre_goes_back_to_each():
    team = TeamView(["a", "b"], alignment=(0.7, 2, 6.0))
    team.on_estimate("a", shifted_estimate((0.0, 0.0)))
    team.on_estimate("b", shifted_estimate((1.7, -2.5)))
    centre, n = team.agreed_estimate()
    assert centre.tolist() == pytest.approx([5.0, 5.0]) and n == 3
    frames = team.in_frames(centre)
    assert frames["a"].tolist() == pytest.approx([5.0, 5.0])
    assert frames["b"].tolist() == pytest.approx([6.7, 2.5])
    # the same offsets without alignment: 3 m apart, no agreement
    plain = TeamView(["a", "b"])
    plain.on_estimate("a", shifted_estimate((0.0, 0.0)))
    plain.on_estimate("b", shifted_estimate((1.7, -2.5)))
    assert plain.agreed_estimate() is None


def test_with_alignment_a_map_sharing_too_few_objects_cannot_agree():
    team = TeamView(["a", "b"], alignment=(0.7, 2, 6.0))
    team.on_estimate("a", shifted_estimate((0.0, 0.0)))
    team.on_estimate("b", shifted_estimate((0.0, 0.0), objects=MAP[:1]))
    assert team.agreed_estimate() is None


def test_an_unaligned_estimate_is_the_first_drones_only_while_a_map_cannot_be_aligned():
    team = TeamView(["a", "b"], alignment=(0.7, 2, 6.0))
    assert team.unaligned_estimate() is None  # no estimates yet
    first = shifted_estimate((0.0, 0.0))
    first.spread_radius = 2.5
    team.on_estimate("a", first)
    team.on_estimate("b", shifted_estimate((1.7, -2.5), objects=MAP[:1]))
    assert team.agreed_estimate() is None
    centre, spread = team.unaligned_estimate()
    assert centre == pytest.approx((5.0, 5.0)) and spread == 2.5
    team.on_estimate("b", shifted_estimate((1.7, -2.5)))  # now it shares enough objects: agreement, no guess
    assert team.agreed_estimate() is not None and team.unaligned_estimate() is None
    plain = TeamView(["a", "b"])  # one common frame: nothing to align, never a guess
    plain.on_estimate("a", shifted_estimate((0.0, 0.0)))
    plain.on_estimate("b", shifted_estimate((1.7, -2.5), objects=MAP[:1]))
    assert plain.unaligned_estimate() is None


def test_spread_radius_is_the_largest_valid_spread():
    team = TeamView(["a", "b", "c"])
    assert team.spread_radius() == 0.0
    team.on_estimate("a", estimate(0, 0, spread=4.5))
    team.on_estimate("b", estimate(0, 0, spread=5.25))
    team.on_estimate("c", estimate(0, 0, valid=False, spread=9.0))
    assert team.spread_radius() == pytest.approx(5.25)
