"""The coverage search's follow-up discs: the required disc, containment, when a new disc starts, the end."""

import math

import pytest

from perception_formation.tools.coverage_follow_up import FollowUpDiscs, disc_contains, required_disc


def test_required_disc_reaches_the_margin_beyond_the_spread():
    assert required_disc((3.0, 4.0), 1.8, 2.0) == ((3.0, 4.0), pytest.approx(3.8))


def test_disc_contains_with_and_without_tolerance():
    outer = ((0.0, 0.0), 5.0)
    assert disc_contains(outer, ((1.0, 0.0), 4.0))  # touching inside
    assert not disc_contains(outer, ((1.0, 0.0), 4.2))
    assert disc_contains(outer, ((1.0, 0.0), 4.2), tolerance=0.25)
    assert not disc_contains(outer, ((3.0, 4.0), 0.5))  # centre on the edge


def test_first_update_sets_the_required_disc_and_counts_it():
    follow = FollowUpDiscs(margin=2.0, max_regions=10)
    assert follow.update((3.2, 4.75), 1.8, 4) == ((3.2, 4.75), pytest.approx(3.8))
    assert follow.regions == 1 and follow.current == ((3.2, 4.75), pytest.approx(3.8)) and follow.known == 4


def test_a_disc_that_found_nothing_new_ends_the_search():
    """Even when the refined estimates move the required disc a little beyond the tolerance."""
    follow = FollowUpDiscs(margin=2.0, max_regions=10)
    follow.update((6.0, 5.7), 5.2, 10)
    assert follow.update((6.4, 5.7), 5.2, 10) is None
    assert follow.regions == 1


def test_new_objects_inside_the_covered_disc_end_the_search():
    follow = FollowUpDiscs(margin=2.0, max_regions=10)
    follow.update((6.0, 5.7), 5.2, 9)
    assert follow.update((6.1, 5.7), 5.2, 10) is None  # the estimates' jitter (within the tolerance)
    assert follow.update((5.0, 5.0), 2.0, 11) is None
    assert follow.regions == 1


def test_new_objects_that_widen_the_required_disc_start_a_new_one():
    """The default world's discs as they grew in a mission: each reaches beyond the last, so each is covered."""
    follow = FollowUpDiscs(margin=2.0, max_regions=10)
    discs = [((3.20, 4.75), 1.8, 4), ((4.17, 5.68), 3.1, 6), ((5.68, 5.24), 3.9, 9), ((6.02, 5.70), 5.2, 10)]
    for centre, spread, known in discs:
        disc = follow.update(centre, spread, known)
        assert disc is not None and disc[1] == pytest.approx(spread + 2.0)
    assert follow.regions == 4
    far = follow.update((6.5, 6.2), 5.2 + 1.5, 11)  # an object beyond the last disc's edge
    assert far == ((6.5, 6.2), pytest.approx(8.7)) and follow.current == far
    assert not disc_contains(((6.02, 5.70), 7.2), far)


def test_at_most_max_regions_discs():
    follow = FollowUpDiscs(margin=1.0, max_regions=2)
    assert follow.update((0.0, 0.0), 1.0, 1) is not None
    assert follow.update((0.0, 0.0), 3.0, 2) is not None
    assert follow.exhausted
    assert follow.update((0.0, 0.0), 9.0, 3) is None
    assert follow.regions == 2


@pytest.mark.parametrize("margin", [0.0, -1.0, math.nan, math.inf])
def test_a_bad_margin_is_refused(margin):
    with pytest.raises(ValueError, match="margin"):
        FollowUpDiscs(margin=margin, max_regions=10)


def test_a_follow_up_disc_is_at_least_min_radius_and_a_required_disc_inside_it_ends_the_search():
    """The default world's discs with the 6 m search region's radius as the least: the first follow-up is 6 m (not
    3.8 m); a required disc inside it starts none, one reaching beyond it is taken as required."""
    follow = FollowUpDiscs(margin=2.0, max_regions=10, min_radius=6.0)
    assert follow.update((3.20, 4.75), 1.8, 4) == ((3.20, 4.75), pytest.approx(6.0))
    assert follow.update((3.5, 5.0), 3.5, 6) is None  # required 5.5 m, inside the 6 m disc
    follow = FollowUpDiscs(margin=2.0, max_regions=10, min_radius=6.0)
    follow.update((3.20, 4.75), 1.8, 4)
    grown = follow.update((6.02, 5.70), 5.2, 10)  # required 7.2 m: beyond, taken as required
    assert grown == ((6.02, 5.70), pytest.approx(7.2))
    with pytest.raises(ValueError, match="min_radius"):
        FollowUpDiscs(margin=2.0, max_regions=10, min_radius=float("nan"))
