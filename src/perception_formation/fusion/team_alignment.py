"""Each neighbour's map transform into the own frame along the team's best-supported chain of pairwise estimates.

map_alignment matches two maps by the objects both hold. Two failures of a single pairwise match, seen in
mission_offsets_coverage.test (sigma = 1 m GPS offsets, coverage search):

- drones that never saw a common object cannot be matched at all: the coverage search gives each drone its own band,
  and the outer bands of three drones share nothing;
- two maps sharing only two objects can be matched wrongly on a repeated layout: the default world's boxes lie on a
  1 m lattice in two colours, and uav1's map fitted two objects of uav2's one lattice step (2.6 m) off, while uav2's
  map fitted all four of its objects into uav3's, and uav3's three of its into uav1's.

A drone holds every neighbour's map, so it can also match the neighbours' maps with each other. The transform of a
neighbour is then composed along the path of pairwise estimates from its map to the own one whose weakest estimate
(fewest shared objects) is the strongest: the widest path, ties to the fewer steps. A direct match of two objects
thus gives way to a chain of matches of three and four, and a neighbour sharing nothing with the own map is reached
through another. No ROS here.
"""

import heapq
import math

import numpy as np

from perception_formation.fusion.map_alignment import MapAlignment, Transform, estimate_transform


def compose(outer, inner):
    """The Transform of `inner` (b -> a) followed by `outer` (a -> own): b -> own."""
    return Transform(outer.theta + inner.theta, outer.rotation @ inner.t + outer.t)


def inverse(transform):
    """The Transform undoing `transform`."""
    rotation_back = transform.rotation.T
    return Transform(-transform.theta, -(rotation_back @ transform.t))


def widest_paths(edges, root):
    """{name: (width, steps, [root, ..., name])} of the widest path from `root` to every name reached through
    `edges` ({(a, b): support}, undirected; support > 0); ties go to fewer steps, then to the smaller names."""
    graph = {}
    for (a, b), support in edges.items():
        graph.setdefault(a, []).append((b, support))
        graph.setdefault(b, []).append((a, support))
    best = {root: (math.inf, 0, [root])}
    heap = [(-math.inf, 0, [root])]
    done = set()
    while heap:
        negative_width, steps, path = heapq.heappop(heap)
        node = path[-1]
        if node in done:
            continue
        done.add(node)
        for other, support in sorted(graph.get(node, ())):
            if other in done:
                continue
            candidate = (min(-negative_width, support), steps + 1, path + [other])
            known = best.get(other)
            if known is None or (candidate[0], -candidate[1]) > (known[0], -known[1]):
                best[other] = candidate
                heapq.heappush(heap, (-candidate[0], candidate[1], candidate[2]))
    return {name: value for name, value in best.items() if name != root}


def chain_transforms(pairwise, root):
    """{name: (Transform into root's frame, width)} along the widest paths of `pairwise` ({(a, b): (Transform
    b -> a, support)}, each unordered pair once)."""
    edges = {pair: support for pair, (transform, support) in pairwise.items() if transform is not None}
    out = {}
    for name, (width, _, path) in widest_paths(edges, root).items():
        total = Transform()
        for a, b in zip(path[:-1], path[1:]):
            step, _ = pairwise[(a, b)] if (a, b) in pairwise else pairwise[(b, a)]
            total = compose(total, step if (a, b) in pairwise else inverse(step))
        out[name] = (total, width)
    return out


def team_transforms(maps, root, inlier_radius, min_shared, max_offset, max_rotation=0.0):
    """{name: (Transform into root's frame, width)} of every map of `maps` ({name: [(colour, position)]}, root's
    included) that a chain of pairwise estimates reaches."""
    names = sorted(maps)
    pairwise = {}
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            pairwise[(a, b)] = estimate_transform(maps[a], maps[b], inlier_radius, min_shared, max_offset, max_rotation)
    return chain_transforms(pairwise, root)


class TeamAlignment(MapAlignment):
    """MapAlignment whose targets come from the team's chains: the own map's match with the neighbour that just sent
    its map is made on every update; the neighbours' matches with each other at most every `refresh` seconds each
    (their maps change slowly, and there are (N - 1)(N - 2) / 2 of them). Every neighbour a chain reaches has its
    kept transform moved towards the chain's by bounded steps, as MapAlignment does for the direct estimate."""

    def __init__(self, own_name, refresh=1.0, **kwargs):
        super().__init__(**kwargs)
        if not (math.isfinite(refresh) and refresh >= 0.0):
            raise ValueError("alignment refresh must be finite and >= 0 s, got %r" % (refresh,))
        self.own_name, self.refresh = own_name, float(refresh)
        self._pairwise = {}  # (a, b) with a < b -> (Transform b -> a or None, support)
        self._made = {}  # (a, b) -> time of the estimate

    def clear(self):
        super().clear()
        self._pairwise, self._made = {}, {}

    def update_team(self, name, own, neighbours, now):
        """`name`'s map arrived (in `neighbours`, {name: [(colour, position)]} of every neighbour's latest confirmed
        objects); returns `name`'s kept transform after the update."""
        self._estimate(self.own_name, name, own, neighbours[name], now)
        for other in neighbours:
            pair = tuple(sorted((name, other)))
            if other != name and not now - self._made.get(pair, -math.inf) < self.refresh:
                self._estimate(name, other, neighbours[name], neighbours[other], now)
        chains = chain_transforms(self._pairwise, self.own_name)
        for other, objects in neighbours.items():
            if other in chains and objects:
                target, width = chains[other]
                self.transforms[other] = self._step(self.transform(other), target, objects)
                self.shared[other] = width
            elif other == name:
                self.shared[other] = self._pairwise.get(tuple(sorted((self.own_name, name))), (None, 0))[1]
        return self.transform(name)

    def _estimate(self, a, b, map_a, map_b, now):
        """The pairwise estimate of b's map into a's, kept under the sorted pair."""
        transform, support = estimate_transform(
            map_a, map_b, self.inlier_radius, self.min_shared, self.max_offset, self.max_rotation
        )
        pair = (a, b) if a < b else (b, a)
        if pair != (a, b) and transform is not None:
            transform = inverse(transform)
        self._pairwise[pair] = (transform, support)
        self._made[pair] = now


def offsets_from(transforms):
    """{name: (2,) translation} of team_transforms' or chain_transforms' result."""
    return {name: np.asarray(transform.t, dtype=float) for name, (transform, _) in transforms.items()}
