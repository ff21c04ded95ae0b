"""The horizontal transform of each neighbour's object map into the own one, from the objects both have seen.

Every drone maps the objects in its own estimated frame, which GPS puts 1-3 m off the others'. Merged as they are,
one object becomes two (the merge gate is about 1.4 m) and the centroid moves. A drone's references go to its own
control manager in its own frame, so the right frame for its goal is its own: each neighbour's map (and its shared
centroid estimate) is moved into it before merging.

The transform is a 2D rigid one, own = R(theta) neighbour + t, with |theta| <= `max_rotation` (0: a translation,
the GPS bias alone; a few degrees for frames whose headings differ). It is found robustly: for each rotation of a
grid over [-max_rotation, max_rotation], every same-colour pair (own object, neighbour object) proposes the shift
between them; a proposal may move the neighbour's map (at its centroid) by at most `max_offset`. The proposal that
brings the most neighbour objects within `inlier_radius` of an own object of their colour wins (ties: the smaller
squared residual), if at least `min_shared` do and no distinct proposal (one pairing some object differently, or
sharing no object with it) brings as many: on a symmetric layout (one colour in a grid, a neighbour seeing part of
it) several shifts fit equally, and then nothing is estimated rather than a guess. The transform is then
fitted to the winner's pairs by least squares, its rotation shrunk towards 0 by a prior of which max_rotation is two
sigma, so two close objects cannot turn a whole map. One mis-coloured or unseen object cannot pull it.
Each accepted estimate moves the kept transform so that no neighbour object moves by more than `max_step`, so a
wrong match cannot throw a map far at once. No ROS here.

`max_offset` comes from the localisation uncertainty (offset_bound): two drones each off by N(0, sigma^2) per axis
are N(0, 2 sigma^2) apart per axis, whose distance exceeds offset_bound(sigma) = 5.26 sigma with probability 0.1 %.
The default covers sigma = 2 m (10.5 m), the issue's largest target; a larger bound only costs more proposals to
rule out, which the distinctness test does.
"""

import math

import numpy as np

#: [m] per axis, the horizontal localisation error of one drone the default max_offset covers
DEFAULT_LOCALISATION_SIGMA = 2.0
#: probability that two drones' offsets are further apart than offset_bound
OFFSET_MISS_PROBABILITY = 1e-3


def offset_bound(sigma, miss_probability=OFFSET_MISS_PROBABILITY):
    """[m] the distance two drones' frames exceed with `miss_probability` when each is off by N(0, sigma^2) per
    horizontal axis (their difference is N(0, 2 sigma^2) per axis, its length Rayleigh distributed)."""
    return math.sqrt(2.0) * sigma * math.sqrt(-2.0 * math.log(miss_probability))


#: Defaults of the FusionConfig fields (object_map mode); off by default: the simulator localises perfectly unless
#: told otherwise, and the field configs (config/uav.yaml, config/realworld.yaml) switch it on.
DEFAULTS = dict(
    alignment=False,
    align_inlier_radius=0.7,
    align_min_shared=2,
    align_max_offset=round(offset_bound(DEFAULT_LOCALISATION_SIGMA), 1),
    align_max_step=0.5,
    align_max_rotation=0.0,
)


def _rotation(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


class Transform:
    """own = R(theta) @ neighbour + t, horizontally; the identity by default."""

    __slots__ = ("theta", "t")

    def __init__(self, theta=0.0, t=(0.0, 0.0)):
        self.theta = float(theta)
        self.t = np.array(t, dtype=float)

    @property
    def rotation(self):
        return _rotation(self.theta)

    def is_identity(self):
        return self.theta == 0.0 and not self.t.any()

    def apply(self, xy):
        """(..., 2) neighbour positions -> own frame."""
        return np.asarray(xy, dtype=float) @ self.rotation.T + self.t


def _angles(b, inlier_radius, max_rotation):
    """The rotation grid: fine enough that one step turns the neighbour's map by at most half an inlier radius."""
    if max_rotation <= 0.0:
        return np.zeros(1)
    extent = float(np.max(np.linalg.norm(b - b.mean(axis=0), axis=1)))
    step = 0.5 * inlier_radius / max(extent, inlier_radius)
    n = int(math.ceil(max_rotation / step))
    return np.linspace(-max_rotation, max_rotation, 2 * n + 1)


def _fit(a, b, inlier_radius, max_rotation):
    """Least-squares rigid transform a ~ R b + t of paired points; theta is the most probable one under the prior
    N(0, (max_rotation / 2)^2) and pair residuals of inlier_radius / 3 per axis (the inlier radius as a three-sigma
    gate), bounded by max_rotation."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    theta = 0.0
    if max_rotation > 0.0:
        da, db = a - ca, b - cb
        cross = float(np.sum(db[:, 0] * da[:, 1] - db[:, 1] * da[:, 0]))
        dot = float(np.sum(db * da))
        ridge = ((inlier_radius / 3.0) / (max_rotation / 2.0)) ** 2
        theta = float(np.clip(math.atan2(cross, dot + ridge), -max_rotation, max_rotation))
    return Transform(theta, ca - _rotation(theta) @ cb)


def estimate_transform(own, neighbour, inlier_radius, min_shared, max_offset, max_rotation=0.0):
    """(Transform, inliers) that takes `neighbour`'s objects onto `own` (lists of (colour, (x, y, ...))), or
    (None, inliers) when fewer than `min_shared` objects agree or a distinct transform fits as many."""
    if not own or not neighbour:
        return None, 0
    a = np.array([p[:2] for _, p in own], dtype=float)
    b = np.array([p[:2] for _, p in neighbour], dtype=float)
    colours = {}
    ca = np.array([colours.setdefault(c, len(colours)) for c, _ in own])
    cb = np.array([colours.setdefault(c, len(colours)) for c, _ in neighbour])
    same = ca[:, None] == cb[None, :]  # (m, n)
    centre = b.mean(axis=0)
    counts, costs, partners, inliers = [], [], [], []
    for theta in _angles(b, inlier_radius, max_rotation):
        rb = b @ _rotation(theta).T
        shifts = (a[:, None, :] - rb[None, :, :])[same]  # (K, 2) proposals
        # how far each moves the neighbour's map at its centroid
        keep = np.linalg.norm(shifts + _rotation(theta) @ centre - centre, axis=1) <= max_offset
        shifts = shifts[keep]
        if not len(shifts):
            continue
        # residual of every neighbour object, moved by every proposal, to the nearest own object of its colour
        moved = rb[None, :, :] + shifts[:, None, :]  # (K, n, 2)
        d2 = np.sum((moved[:, :, None, :] - a[None, None, :, :]) ** 2, axis=3)  # (K, n, m)
        d2 = np.where(same.T[None, :, :], d2, np.inf)
        nearest = d2.min(axis=2)  # (K, n)
        inlier = nearest <= inlier_radius**2
        counts.append(inlier.sum(axis=1))
        costs.append(np.where(inlier, nearest, 0.0).sum(axis=1))
        partners.append(d2.argmin(axis=2))  # (K, n) own object of each neighbour object
        inliers.append(inlier)
    if not counts:
        return None, 0
    counts, costs = np.concatenate(counts), np.concatenate(costs)
    partners, inliers = np.concatenate(partners), np.concatenate(inliers)
    best = int(np.lexsort((costs, -counts))[0])
    if counts[best] < min_shared:
        return None, int(counts[best])
    # a rival explains as many objects with other pairs: it pairs an object differently or shares none with best
    both = inliers & inliers[best]
    distinct = np.any(both & (partners != partners[best]), axis=1) | ~np.any(both, axis=1)
    if np.any((counts >= counts[best]) & distinct):
        return None, int(counts[best])
    members = np.flatnonzero(inliers[best])
    return _fit(a[partners[best][members]], b[members], inlier_radius, max_rotation), int(counts[best])


class MapAlignment:
    """The kept transform of every neighbour's map (the identity until one is estimated), moved by bounded steps."""

    def __init__(
        self, inlier_radius=0.7, min_shared=2, max_offset=DEFAULTS["align_max_offset"], max_step=0.5, max_rotation=0.0
    ):
        if not (inlier_radius > 0 and max_offset > 0 and max_step > 0):
            raise ValueError("alignment radius, max_offset and max_step must be > 0")
        if int(min_shared) != min_shared or min_shared < 1:
            raise ValueError("alignment min_shared must be an integer >= 1, got %r" % (min_shared,))
        if not 0.0 <= max_rotation <= math.pi / 4:
            raise ValueError("alignment max_rotation must be in [0, pi/4] rad, got %r" % (max_rotation,))
        self.inlier_radius = float(inlier_radius)
        self.min_shared = int(min_shared)
        self.max_offset = float(max_offset)
        self.max_step = float(max_step)
        self.max_rotation = float(max_rotation)
        self.transforms = {}
        self.shared = {}  # name -> inliers of the last estimate

    def clear(self):
        self.transforms = {}
        self.shared = {}

    def transform(self, name):
        """The Transform the neighbour's map is moved by (the identity when not known)."""
        return self.transforms.get(name, Transform())

    def offset(self, name):
        """(2,) the translation of the neighbour's transform."""
        return self.transform(name).t

    def update(self, name, own, neighbour):
        """Re-estimate `name`'s transform from the own and its confirmed objects ((colour, position) lists); returns
        the kept transform."""
        estimate, self.shared[name] = estimate_transform(
            own, neighbour, self.inlier_radius, self.min_shared, self.max_offset, self.max_rotation
        )
        if estimate is not None:
            self.transforms[name] = self._step(self.transform(name), estimate, neighbour)
        return self.transform(name)

    def _step(self, kept, estimate, neighbour):
        """The transform a share of the way from `kept` to `estimate` that moves no neighbour object by more than
        max_step (the move is nearly linear in the share; a few rescalings bring it under)."""
        b = np.array([p[:2] for _, p in neighbour], dtype=float)
        share, step = 1.0, estimate
        for margin in (1.0, 0.999, 0.999, 0.999):  # exact for a translation; a rotation's curve needs a margin
            moves = float(np.max(np.linalg.norm(step.apply(b) - kept.apply(b), axis=1)))
            if moves <= self.max_step:
                return step
            share *= margin * self.max_step / moves
            step = Transform(kept.theta + share * (estimate.theta - kept.theta), kept.t + share * (estimate.t - kept.t))
        return step if moves <= self.max_step else kept
