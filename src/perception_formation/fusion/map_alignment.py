"""The horizontal offset of each neighbour's object map relative to the own one, from the objects both have seen.

Every drone maps the objects in its own estimated frame, which GPS puts 1-3 m off the others'. Merged as they are,
one object becomes two (the merge gate is about 1.4 m) and the centroid moves. A drone's references go to its own
control manager in its own frame, so the right frame for its goal is its own: each neighbour's map (and its shared
centroid estimate) is shifted into it before merging.

The offset is a translation (GPS bias; heading errors of a few degrees are left to the merge gate), found robustly:
every same-colour pair (own object, neighbour object) proposes the shift between them, up to `max_offset`; the
proposal that brings the most neighbour objects within `inlier_radius` of an own object of their colour wins (ties:
the smaller squared residual), if at least `min_shared` do; the offset is the mean shift of those pairs. So one
mis-coloured or unseen object cannot pull it. Each accepted estimate moves the kept offset by at most `max_step`,
so a wrong match (objects of one colour in a regular grid) cannot throw a map far at once. No ROS here.
"""

import numpy as np

#: Defaults of the FusionConfig fields (object_map mode); off by default: the simulator localises perfectly unless
#: told otherwise, and the field configs (config/uav.yaml, config/realworld.yaml) switch it on.
DEFAULTS = dict(alignment=False, align_inlier_radius=0.7, align_min_shared=2, align_max_offset=6.0, align_max_step=0.5)


def estimate_offset(own, neighbour, inlier_radius, min_shared, max_offset):
    """(offset (2,), inliers) that takes `neighbour`'s objects onto `own` (lists of (colour, (x, y, ...))), or
    (None, inliers) when fewer than `min_shared` objects agree."""
    if not own or not neighbour:
        return None, 0
    a = np.array([p[:2] for _, p in own], dtype=float)
    b = np.array([p[:2] for _, p in neighbour], dtype=float)
    colours = {}
    ca = np.array([colours.setdefault(c, len(colours)) for c, _ in own])
    cb = np.array([colours.setdefault(c, len(colours)) for c, _ in neighbour])
    same = ca[:, None] == cb[None, :]  # (m, n)
    shifts = (a[:, None, :] - b[None, :, :])[same]  # (K, 2) proposals
    shifts = shifts[np.linalg.norm(shifts, axis=1) <= max_offset]
    if not len(shifts):
        return None, 0
    # residual of every neighbour object, moved by every proposal, to the nearest own object of its colour
    moved = b[None, :, :] + shifts[:, None, :]  # (K, n, 2)
    d2 = np.sum((moved[:, :, None, :] - a[None, None, :, :]) ** 2, axis=3)  # (K, n, m)
    d2 = np.where(same.T[None, :, :], d2, np.inf)
    nearest = d2.min(axis=2)  # (K, n)
    inlier = nearest <= inlier_radius**2
    counts = inlier.sum(axis=1)
    cost = np.where(inlier, nearest, 0.0).sum(axis=1)
    best = int(np.lexsort((cost, -counts))[0])
    if counts[best] < min_shared:
        return None, int(counts[best])
    partner = d2[best].argmin(axis=1)  # own object of each neighbour object
    members = np.flatnonzero(inlier[best])
    offset = np.mean(a[partner[members]] - b[members], axis=0)
    return offset, int(counts[best])


class MapAlignment:
    """The kept offset of every neighbour's map (zeros until one is estimated), moved by bounded steps."""

    def __init__(self, inlier_radius=0.7, min_shared=2, max_offset=6.0, max_step=0.5):
        if not (inlier_radius > 0 and max_offset > 0 and max_step > 0):
            raise ValueError("alignment radius, max_offset and max_step must be > 0")
        if int(min_shared) != min_shared or min_shared < 1:
            raise ValueError("alignment min_shared must be an integer >= 1, got %r" % (min_shared,))
        self.inlier_radius = float(inlier_radius)
        self.min_shared = int(min_shared)
        self.max_offset = float(max_offset)
        self.max_step = float(max_step)
        self.offsets = {}
        self.shared = {}  # name -> inliers of the last estimate

    def clear(self):
        self.offsets = {}
        self.shared = {}

    def offset(self, name):
        """(2,) the neighbour's map is shifted by (zeros when not known)."""
        return self.offsets.get(name, np.zeros(2))

    def update(self, name, own, neighbour):
        """Re-estimate `name`'s offset from the own and its confirmed objects ((colour, position) lists); returns
        the kept offset."""
        estimate, self.shared[name] = estimate_offset(
            own, neighbour, self.inlier_radius, self.min_shared, self.max_offset
        )
        if estimate is not None:
            kept = self.offset(name)
            step = estimate - kept
            norm = float(np.linalg.norm(step))
            if norm > self.max_step:
                step *= self.max_step / norm
            self.offsets[name] = kept + step
        return self.offset(name)
