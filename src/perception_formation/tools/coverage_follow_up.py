"""Which disc the coverage search covers after its search region (issue 14), without rospy.

After the search region, the ground next to every object found must be seen: the required disc is centred on the
fused centroid and reaches `margin` beyond the farthest known object (the estimates' spread radius). The mission
covers the required disc; while it is being covered, newly found objects that make the required disc reach beyond
the one being covered switch the drones to the new one at once (they do not first finish a disc that is no longer
what the rule asks for). The search ends when the disc being covered is complete and contains the required disc
of everything then known: no object can lie within `margin` of a known one unseen. A required disc inside the one
covered (within `tolerance`, the estimates' jitter) starts nothing new.
"""

import math


def required_disc(centre, spread_radius, margin):
    """((x, y), radius) of the disc reaching `margin` beyond the farthest known object."""
    return (float(centre[0]), float(centre[1])), float(spread_radius) + float(margin)


def disc_contains(outer, inner, tolerance=0.0):
    """True when the disc `inner` ((x, y), r) lies within `outer` grown by `tolerance`."""
    (ox, oy), outer_r = outer
    (ix, iy), inner_r = inner
    return math.hypot(ix - ox, iy - oy) + inner_r <= outer_r + tolerance


class FollowUpDiscs:
    """The follow-up discs of one search: `update` with the agreed centroid and spread gives the disc to cover
    next, or None when the one being covered already holds the required disc (or `max_regions` were set)."""

    def __init__(self, margin, max_regions, tolerance=0.25):
        if not (math.isfinite(margin) and margin > 0):
            raise ValueError("follow-up margin must be finite and > 0, got %r" % (margin,))
        self.margin, self.max_regions, self.tolerance = float(margin), int(max_regions), float(tolerance)
        self.current = None
        self.regions = 0

    @property
    def exhausted(self):
        return self.regions >= self.max_regions

    def update(self, centre, spread_radius):
        """The new disc ((x, y), radius) to cover, or None to go on with the current one (or end once it is
        complete)."""
        wanted = required_disc(centre, spread_radius, self.margin)
        if self.current is not None and disc_contains(self.current, wanted, self.tolerance):
            return None
        if self.exhausted:
            return None
        self.current = wanted
        self.regions += 1
        return wanted
