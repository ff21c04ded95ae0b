"""One drone's part of the cooperative coverage search: region -> partition -> own boustrophedon -> goal point.

Every drone computes the same partition from what all drones share: the region (search centre and radius, or a
polygon, clipped to the safety area), its cells not yet seen in the merged coverage map when the plan starts, and
the sorted names of the live team members (from their claims). The plan's epoch counts the changes of region or
team; a drone adopts a neighbour's higher epoch, so the team shows one number per plan.

In the search's first region the bands go to the drones by where they are. Each drone's anchor is its position at
its first goal under a plan, fixed for that plan and shared with its map (CoverageSummary), keyed by the plan's
identity (plan_key: the region and the team, the same number on every drone; the epoch is not, it counts each
drone's own changes). Once a drone holds every live member's anchor for the plan, the bands go by the assignment
whose longest time from an anchor to the end of its band's sweep is the least (control.coverage_partition); until
then by name order, and the path is replanned only if the own band changes. Positions from claims would not do:
they differ between observers by the messages' latency, and two drones taking the same band leave one unswept.
The new ground of a follow-up region is a crescent at its rim: it is cut into sectors around the disc's centre
(starting in the crescent's widest angular gap; control.coverage_partition.sectors), assigned by the anchors over
the sectors of the disc's cells outside the earlier regions (geometry every drone shares), with fewer sectors than
drones when that ends the last one sooner. Row bands of a crescent held a piece at each of its ends (a band of the
7.2 m disc ran from x = 0 to 12 m across seen ground) and the drones flew 8-11 m to them. A follow-up disc holds
every cell it reaches into (CoverageRegion.from_disc's `touching`): by the cells' centres an object 0.08 m inside
the rim lay in a cell outside the region, never seen, and the disc "found nothing new" (seed 32, 3 drones: 4 of
10 objects found). bench_search's ROS-free missions (`--ros-free 50`, 51 missions per team, 2026-12-24 07:22 UTC):
3 drones 63.0 s on average (ratio 1.72, at most 74.6 s), 5 drones 59.2 s (1.78, at most 73.4 s), every object
found in all 102, against 67.6 s (1.94) and 63.2 s (1.96) with row bands by name order (one object missed); the
cells by their centres: 60.2 s and 58.4 s, an object missed in 2 of the 102.

Each drone sweeps the unseen cells of its own part along a boustrophedon path, starting from where it is, behind a
goal point moving at the search speed; at the transit speed on the way from where the drone was to its first lane,
and wherever the camera over the goal point would see no cell of the part left to see (e.g. across ground already
seen between two pieces of a lane). The goal point is held at most `lookahead` ahead of the drone, so a drone
slowed by a neighbour or the safety filter does not lose its path, and at each turn of the path until the drone is
within `corner_tolerance` of it, so that it does not cut the corners at the lane ends, whose cells it would have to
come back for (a drone that cannot get there, e.g. held by the safety filter, is let on after CORNER_WAIT_S). With
its path done and its part not yet wholly seen, it flies to the nearest unseen cell of its part, then of the region
(what a slow or lost drone left). The search is complete when the merged coverage map reaches the threshold, both
over the region and over the region's cells that were not yet seen when the region was set (its fresh ground): the
drone then holds where it is.

Why the second share: the cells still unseen when a region reaches the threshold lie at its rim (the lane ends
meet the curved edge, the clean-up takes them last). A follow-up disc (tools/coverage_follow_up) is mostly ground
seen before, and its fresh ground is a crescent at its rim, just where the next object is expected (the disc
reaches the margin beyond the farthest known one): the region's 1 % was a large share of the crescent (4 of 446
cells, 7 % of its 59 fresh ones, in a traced bench_search mission whose object lay 0.15 m inside the last
disc's edge, never seen). For the first region both shares are the same. The camera's ground beyond the region is
marked only in whole cells (CoverageMap.mark's whole_outside): it lies at the footprint's edge, and a cell whose
centre was seen there hid an object from the next disc, which counted it seen.
"""

import math
import zlib

import numpy as np

from perception_formation.control.coverage_map import CoverageMap
from perception_formation.control.coverage_partition import gap_angle, partition, sectors
from perception_formation.control.coverage_path import LanePlan, boustrophedon, path_length
from perception_formation.control.coverage_region import CoverageRegion

#: [s] the goal point waits at most this long at a turn for the drone to come close
CORNER_WAIT_S = 5.0


class Polyline:
    """A path of waypoints parameterised by arc length."""

    def __init__(self, waypoints):
        self.points = np.asarray(waypoints, dtype=float).reshape(-1, 2)
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1) if len(self.points) > 1 else np.zeros(0)
        self.cumulative = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(self.cumulative[-1])

    def point_at(self, s):
        s = min(max(float(s), 0.0), self.length)
        k = int(np.searchsorted(self.cumulative, s, side="right")) - 1
        k = min(max(k, 0), len(self.points) - 2)
        if len(self.points) == 1:
            return self.points[0].copy()
        span = self.cumulative[k + 1] - self.cumulative[k]
        t = 0.0 if span <= 0 else (s - self.cumulative[k]) / span
        return self.points[k] + min(max(t, 0.0), 1.0) * (self.points[k + 1] - self.points[k])

    def project(self, p, s_lo, s_hi):
        """Arc length of the point of the path between s_lo and s_hi nearest p."""
        best_s, best_d = min(max(s_lo, 0.0), self.length), float("inf")
        for k in range(len(self.points) - 1):
            c0, c1 = self.cumulative[k], self.cumulative[k + 1]
            if c1 < s_lo or c0 > s_hi or c1 <= c0:
                continue
            a, d = self.points[k], self.points[k + 1] - self.points[k]
            t = float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
            s = min(max(c0 + t * (c1 - c0), s_lo), s_hi)
            dist = float(np.linalg.norm(self.point_at(s) - p))
            if dist < best_d:
                best_s, best_d = s, dist
        return best_s


class CoverageSearch:
    """Plan and progress of one drone's coverage search."""

    def __init__(
        self,
        own_name,
        footprint,
        heading=0.0,
        cell=0.5,
        overlap=0.2,
        edge_margin=0.3,
        speed=0.444,
        threshold=0.99,
        lookahead=3.0,
        transit_speed=1.5,
        corner_tolerance=0.5,
        safety_area=None,
        area_margin=0.0,
        polygon=None,
    ):
        checks = (
            ("cell", cell),
            ("speed", speed),
            ("lookahead", lookahead),
            ("transit_speed", transit_speed),
            ("corner_tolerance", corner_tolerance),
        )
        for name, value in checks:
            if not (math.isfinite(value) and value > 0):
                raise ValueError("coverage %s must be finite and > 0, got %r" % (name, value))
        if not (math.isfinite(threshold) and 0.0 < threshold <= 1.0):
            raise ValueError("coverage threshold must be in (0, 1], got %r" % (threshold,))
        self.own_name = own_name
        self.footprint = footprint
        self.heading = float(heading)
        self.lanes = LanePlan(footprint, self.heading, overlap, edge_margin)
        self.edge_margin = float(edge_margin)
        self.cell, self.speed, self.threshold, self.lookahead = float(cell), float(speed), float(threshold), lookahead
        self.transit_speed = float(transit_speed)
        self.corner_tolerance = float(corner_tolerance)
        self.safety_area, self.area_margin = safety_area, float(area_margin)
        self.polygon = None if polygon is None else np.asarray(polygon, dtype=float)
        self.region = None
        self.map = None
        self.names = ()
        self.epoch = 0
        self.path = None
        self.progress = 0.0
        self._corner = 1  # index of the next path point the drone has to pass close by
        self._waited = 0.0  # [s] the goal point has waited at that point
        self._region_spec = None
        self._hold = None
        self._part = None
        self._fresh = np.zeros((0, 2), dtype=int)  # the region's cells not seen when it was set
        self._plan_cells = None  # the cells the plan splits (unseen at its first goal)
        self._follow_up = False  # the region was set when the one before was covered (the search's first is not)
        self._earlier = set()  # the cells of the regions covered before the current one
        self._new_cells = None  # the current region's cells outside the earlier regions (shared by every drone)
        self._by_anchors = False  # the own part was assigned by the anchors (else by name order)
        self._anchors = {}  # name -> (plan key, (x, y)): the last anchor each drone shared, the own one included
        # the map keeps what the camera sees around the region's box as well (for the next region)
        self._pad = int(math.ceil(max(footprint.half_x, footprint.half_y) / self.cell))

    # -- what the team shares ----------------------------------------------------------------------------------
    def set_region(self, center, radius):
        """The disc (or the configured polygon) to cover; a changed region starts a new plan, keeping what the old
        map saw (the cells share the grid)."""
        spec = (
            ("polygon",)
            if self.polygon is not None
            else (round(float(center[0]), 6), round(float(center[1]), 6), round(float(radius), 6))
        )
        if spec == self._region_spec:
            return False
        # a follow-up comes after a region covered; the disc of the configured circle, set before the search, is not
        follow_up = self.complete
        if self.polygon is not None:
            region = CoverageRegion.from_polygon(self.polygon, self.cell, self.safety_area, self.area_margin)
        else:  # a follow-up disc holds every cell it reaches into
            region = CoverageRegion.from_disc(center, radius, self.cell, self.safety_area, self.area_margin, follow_up)
        old = self.map
        self._follow_up = follow_up
        if follow_up:
            self._earlier |= set(map(tuple, self.region.cell_indices().tolist()))
        cells = region.cell_indices()
        new = np.array([tuple(c) not in self._earlier for c in cells.tolist()], dtype=bool)
        self._new_cells = cells[new] if np.any(new) else cells
        self.region, self.map, self._region_spec = region, CoverageMap(region, self._pad), spec
        if old is not None:
            self.map.merge(old.summary())
        self._fresh = self.map.unseen_cells()
        self._new_plan()
        return True

    def set_team(self, names):
        """The live team (own name included); a changed team starts a new plan."""
        team = tuple(sorted(set(names) | {self.own_name}))
        if team == self.names:
            return False
        self.names = team
        self._new_plan()
        return True

    def adopt_epoch(self, epoch):
        """A neighbour's epoch: the team shows the highest."""
        self.epoch = max(self.epoch, int(epoch))

    def merge(self, summary):
        return 0 if self.map is None else self.map.merge(summary)

    def set_anchor(self, name, plan_key, xy):
        """A drone's anchor: where it was when it adopted the plan `plan_key` (it shares it with its map)."""
        self._anchors[name] = (int(plan_key), (float(xy[0]), float(xy[1])))

    @property
    def plan_key(self):
        """Identity of the plan's shared inputs (the region and the team), the same number on every drone."""
        return zlib.crc32(repr((self._region_spec, self.names)).encode())

    @property
    def anchor(self):
        """(plan key, (x, y)) of the own anchor; None before the first goal under a plan."""
        return self._anchors.get(self.own_name)

    def plan_anchors(self):
        """{name: (x, y)} of every live member's anchor for the current plan; None while one is missing."""
        key = self.plan_key
        out = {}
        for name in self.names:
            held = self._anchors.get(name)
            if held is None or held[0] != key:
                return None
            out[name] = held[1]
        return out

    def _new_plan(self):
        self.epoch += 1
        self.path = None
        self._part = None
        self._hold = None
        self._plan_cells = None
        self._by_anchors = False

    # -- reading -----------------------------------------------------------------------------------------------
    @property
    def fraction(self):
        return 0.0 if self.map is None else self.map.fraction

    @property
    def fresh_fraction(self):
        """Share of the region's fresh ground (its cells not seen when it was set) seen since (1 without any)."""
        if self.map is None or len(self._fresh) == 0:
            return 1.0
        return float(np.mean(self.map.is_seen(self._fresh)))

    @property
    def complete(self):
        return self.map is not None and self.map.fraction >= self.threshold and self.fresh_fraction >= self.threshold

    def own_part(self):
        """(K, 2) global cell indices of the own part under the current plan: the share of the region's cells not
        seen when the plan was made (the first goal under it); bands by name order until every live member's anchor
        for the plan is known, then by the anchors."""
        if self.region is None or not self.names:
            return np.zeros((0, 2), dtype=int)
        if self._part is None:
            if self._plan_cells is None:
                self._plan_cells = self.map.unseen_cells()
            anchors = self.plan_anchors()
            cost = None if anchors is None else (lambda name, band: self._band_time(anchors[name], band))
            ref, split = None, None
            if self._follow_up and self.polygon is None:  # sectors of the crescent, cut in its gap
                ref, centre = self._new_cells, self._region_spec[:2]
                start = gap_angle(self.region, ref, centre)
                split = lambda c, k: sectors(self.region, k, c, centre, start)  # noqa: E731
            self._part = partition(self.region, self.names, self._plan_cells, cost, ref, split)[self.own_name]
            self._by_anchors = anchors is not None
        return self._part

    def _band_time(self, start, cells):
        """[s] from `start` to the end of the band's sweep: the transit to its nearest start, then the path."""
        waypoints = boustrophedon(cells, self.cell, self.lanes, start)
        if len(waypoints) == 0:
            return 0.0
        transit = float(np.linalg.norm(waypoints[0] - np.asarray(start, dtype=float)))
        return transit / self.transit_speed + path_length(waypoints) / self.speed

    # -- the tick ----------------------------------------------------------------------------------------------
    def mark(self, own, heading):
        """Mark what the camera sees from `own` (x, y, z) at `heading`: the footprint at the height, less the margin
        (beyond the region, whole cells only)."""
        if self.map is None or not own[2] > 0:
            return 0
        scale = own[2] / self.footprint.height
        half_x = self.footprint.half_x * scale - self.edge_margin
        half_y = self.footprint.half_y * scale - self.edge_margin
        return self.map.mark(own[:2], heading, half_x, half_y, whole_outside=True)

    def goal(self, own_xy, dt):
        """The goal point (x, y) for this tick; None before a region and a team are known."""
        if self.map is None or not self.names:
            return None
        own_xy = np.asarray(own_xy, dtype=float)[:2]
        if self.complete:
            if self._hold is None:
                self._hold = own_xy.copy()
            return self._hold.copy()
        self._hold = None
        if self.anchor is None or self.anchor[0] != self.plan_key:
            self.set_anchor(self.own_name, self.plan_key, own_xy)
        if not self._by_anchors and self.plan_anchors() is not None:
            before, self._part = self._part, None  # the anchors are all known: the parts by where the drones were
            if before is None or not np.array_equal(before, self.own_part()):
                self.path = None
        if self.path is None:
            unseen = self.own_part()
            unseen = unseen[~self.map.is_seen(unseen)]
            waypoints = boustrophedon(unseen, self.cell, self.lanes, own_xy)
            self.path = Polyline(np.vstack([own_xy[None, :], waypoints]))
            self.progress = 0.0
            self._corner, self._waited = 1, 0.0
        if self.progress < self.path.length:
            s_drone = self.path.project(own_xy, self.progress - 2.0 * self.lookahead, self.progress + self.lookahead)
            transit = len(self.path.points) > 1 and self.progress < self.path.cumulative[1]
            if not transit:
                transit = not self._new_ground_at(self.path.point_at(self.progress))
            step = (self.transit_speed if transit else self.speed) * max(dt, 0.0)
            points = self.path.points
            while self._corner < len(points) and (
                np.linalg.norm(points[self._corner] - own_xy) <= self.corner_tolerance or self._waited > CORNER_WAIT_S
            ):
                self._corner += 1
                self._waited = 0.0
            cap = self.path.cumulative[self._corner] if self._corner < len(points) else self.path.length
            self.progress = min(self.progress + step, s_drone + self.lookahead, cap)
            self._waited = self._waited + dt if self.progress >= cap and dt > 0 else 0.0
            return self.path.point_at(self.progress)
        return self._cleanup_goal(own_xy)

    def _new_ground_at(self, xy):
        """True when the camera over `xy` would see a cell of the own part not yet seen (within one cell)."""
        cells = self.own_part()
        cells = cells[~self.map.is_seen(cells)]
        if len(cells) == 0:
            return False
        d = np.abs(self.region.centres(cells) - xy)
        half_x, half_y = self.lanes.reach + self.cell, 0.5 * self.lanes.width + self.cell
        return bool(np.any((d[:, 0] <= half_x) & (d[:, 1] <= half_y)))

    def _cleanup_goal(self, own_xy):
        """Towards the nearest unseen cell of the own part, else of the region, at most the lookahead away."""
        candidates = self.own_part()
        candidates = candidates[~self.map.is_seen(candidates)]
        if len(candidates) == 0:
            candidates = self.map.unseen_cells()
        if len(candidates) == 0:
            return own_xy.copy()
        centres = self.region.centres(candidates)
        target = centres[int(np.argmin(np.sum((centres - own_xy) ** 2, axis=1)))]
        d = target - own_xy
        dist = float(np.linalg.norm(d))
        return target if dist <= self.lookahead else own_xy + d * (self.lookahead / dist)
