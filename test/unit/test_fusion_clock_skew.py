"""ClockSkew: a neighbour whose stamps lead the local clock is reported, with its lead; agreeing clocks are not."""

import pytest

from perception_formation.fusion.clock_skew import ClockSkew


def test_a_neighbour_ahead_is_reported_until_its_stamps_fall_back():
    skew = ClockSkew(0.05)
    assert not skew.observe("uav2", 99.9, 100.0)  # the usual: stamped before it arrives
    assert skew.observe("uav3", 100.8, 100.0)
    assert skew.ahead() == {"uav3": pytest.approx(0.8)}
    assert skew.describe().startswith("uav3 0.80 s ahead of this clock") and "chrony" in skew.describe()
    assert not skew.observe("uav3", 100.02, 100.0)  # within the tolerance
    assert skew.ahead() == {} and skew.describe() == ""


def test_several_neighbours_ahead_are_listed_in_order():
    skew = ClockSkew(0.0)
    skew.observe("uav3", 5.5, 5.0)
    skew.observe("uav2", 6.0, 5.0)
    assert list(skew.ahead()) == ["uav2", "uav3"] and "uav2 1.00 s, uav3 0.50 s" in skew.describe()


def test_a_negative_tolerance_is_refused():
    with pytest.raises(ValueError):
        ClockSkew(-0.1)
