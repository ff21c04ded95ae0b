"""Which disc the coverage search covers after its search region (issue 14), without rospy.

After the search region, the ground next to every object found must be seen: the required disc is centred on the
fused centroid and reaches `margin` beyond the farthest known object (the estimates' spread radius). The mission
covers the required disc, and once it is complete asks for the disc the objects then known require: the search ends
when the covered disc found no new object (the required disc is the same, up to the estimates' refinement), or when
the required disc lies within the one covered (within `tolerance`, the estimates' jitter): no object can lie within
`margin` of a known one unseen. Objects found inside the covered disc that do not widen the required one start no
new disc (the search used to cover one more whenever a disc found anything new).

A follow-up disc is never smaller than `min_radius` (the mission's --coverage-min-follow-up, 6 m: the default search
region's radius): every disc is a new partition with its transits, which pay only for a disc of some size. Before,
the objects known after the 6 m search region of the default world required a 3.8 m disc, then 5.1 m and 7.2 m;
with 6 m as the least the 3.8 m disc became a 6 m one that found most of the cluster at once (`bench_search.py
--ros-free 10`, 3 drones: 57.6 s instead of 63.2 s, the ten moved take-offs 60.8 s instead of 62.7 s on average;
5 drones with their 9 m search region 57.0 s instead of 59.4 s, 58.9 s instead of 59.5 s; every object found in
all).

Ending the search instead when the ground within `margin` of every known object is seen (and covering the disc
around that ground still unseen when it holds less unseen ground than the required disc) was tried and is not
done: in a ROS-free run of the default world with 3 drones it ended the search with 8 of the 10 objects known
(38.6 s). The objects lie up to 3 m from their nearest neighbour, farther than the 2 m margin, so only the
centroid's disc, reaching `margin` beyond the farthest object, takes them all in.

Switching the drones to a grown disc as soon as a new object needs it, before the current one is complete, was
tried and is not done: in the ROS-free three-drone run of the default world it took 56.2 s instead of 50.6 s (every
switch is a new partition, and the drones leave their bands half swept), with five drones 56.2 s against 56.6 s.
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
    next, or None when the one covered already holds the required disc (or `max_regions` were set)."""

    def __init__(self, margin, max_regions, tolerance=0.25, min_radius=0.0):
        if not (math.isfinite(margin) and margin > 0):
            raise ValueError("follow-up margin must be finite and > 0, got %r" % (margin,))
        if not (math.isfinite(min_radius) and min_radius >= 0):
            raise ValueError("follow-up min_radius must be finite and >= 0, got %r" % (min_radius,))
        self.margin, self.max_regions, self.tolerance = float(margin), int(max_regions), float(tolerance)
        self.min_radius = float(min_radius)
        self.current = None
        self.known = None  # objects known when the current disc was set
        self.regions = 0

    @property
    def exhausted(self):
        return self.regions >= self.max_regions

    def update(self, centre, spread_radius, known):
        """The next disc ((x, y), radius) to cover, given the agreed centroid, spread and number of objects known:
        the required disc, at least `min_radius` wide; None: the search ends."""
        wanted = required_disc(centre, spread_radius, self.margin)
        if self.current is not None and (known <= self.known or disc_contains(self.current, wanted, self.tolerance)):
            return None
        if self.exhausted:
            return None
        self.current, self.known = (wanted[0], max(wanted[1], self.min_radius)), int(known)
        self.regions += 1
        return self.current
