"""Network Kalman filter (thesis Algorithm 1) for any number of drones.

Every drone runs one filter. Prediction: the latest fused estimates of all drones whose estimate is fresh (the own
one included) are moved to the measurement time by A(dt) and averaged; the averaged covariance gets the process
noise Q once. Correction: the own measurement with its own covariance. The thesis' single/double/triple detection
cases (Table 3.2) are what this gives when one, two or three drones have a fresh estimate; with none, the filter
starts from the measurement.

Two averagings are offered:
- MEAN: the thesis' plain mean of states and covariances. It re-counts information that the drones already share
  (every estimate contains the others' past estimates), and weighs a poor estimate like a good one.
- INFORMATION: covariance-intersection with equal weights, P^-1 = mean(P_i^-1), x = P mean(P_i^-1 x_i). Each state
  is weighted by its confidence, and the covariance stays conservative for any unknown correlation between the
  drones' estimates (docs/fusion.md has the measured comparison).

Two corrections with the own measurement:
- KALMAN: the thesis' Kalman update; right when the measurement is independent of the prior (centroid_memory: the
  own camera frame, which no neighbour's estimate holds).
- INTERSECTION: covariance intersection (ConstantVelocityKF.update_intersection); for a measurement that already
  holds what the prior was built from (object_map: the merged map's centroid contains the neighbours' maps, which
  their shared estimates, and so the averaged prior, were made of). A Kalman update would count that information
  again on every frame and make the estimate overconfident (docs/fusion.md has the measured NEES).

A drone that has no measurement of its own follows the network with `propagate` (prediction only, no correction).
An estimate is never moved forward by wall-clock time: without new information it is kept as it is.

The fused estimate is never left unusable (non-finite, not a covariance): a neighbour's estimate outside the input
bounds is refused, an own measurement outside them is rejected, an update or prediction whose result would be
unusable is rejected and the previous estimate kept, and an estimate found unusable is reset.
"""

import numpy as np

from perception_formation.fusion.gating import ACCEPT, JUMP, REJECT, mahalanobis_squared
from perception_formation.fusion.input_validation import InputBounds
from perception_formation.fusion.kalman import ConstantVelocityKF, H, symmetrise

MEAN = "mean"
INFORMATION = "information"
AVERAGINGS = (MEAN, INFORMATION)
KALMAN = "kalman"
INTERSECTION = "intersection"
CORRECTIONS = (KALMAN, INTERSECTION)

INITIALISED = "initialised"


class SharedEstimate:
    """One drone's fused estimate as it is exchanged: state (6,), covariance (6x6), measurement stamp [s]."""

    __slots__ = ("name", "stamp", "x", "P", "valid", "spread", "num_objects")

    def __init__(self, name, stamp, x, P, valid=True, spread=0.0, num_objects=0):
        self.name = name
        self.stamp = float(stamp)
        self.x = np.array(x, dtype=float).reshape(6)
        self.P = np.array(P, dtype=float).reshape(6, 6)
        self.valid = bool(valid)
        self.spread = float(spread)
        self.num_objects = int(num_objects)


def problem_of(estimate, bounds=None):
    """Why an estimate cannot be used (None if it can): invalid, or a field outside the input bounds (default
    InputBounds(): finite, bounded position, velocity, spread and object count, covariance SPD in a sane range)."""
    if not estimate.valid:
        return "not valid"
    if not np.isfinite(estimate.stamp):
        return "stamp is not finite"
    bounds = InputBounds() if bounds is None else bounds
    return bounds.problem_of_estimate(estimate.x[:3], estimate.x[3:], estimate.P, estimate.spread, estimate.num_objects)


def usable(x, P):
    """True when a state (6,) and covariance (6x6) can be fused and shared: finite, P symmetric positive definite."""
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(P))):
        return False
    try:
        np.linalg.cholesky(symmetrise(P))
    except np.linalg.LinAlgError:
        return False
    return True


def average_mean(states, covariances):
    """Thesis averaging: plain mean of the states (N x 6) and of the covariances (N x 6 x 6)."""
    return np.mean(states, axis=0), symmetrise(np.mean(covariances, axis=0))


def average_information(states, covariances):
    """Covariance intersection with equal weights: mean of the information matrices and vectors."""
    infos = np.linalg.inv(np.asarray(covariances, dtype=float))
    info = np.mean(infos, axis=0)
    vector = np.einsum("nij,nj->i", infos, np.asarray(states, dtype=float)) / len(infos)
    cov = symmetrise(np.linalg.inv(info))
    return cov.dot(vector), cov


_AVERAGE = {MEAN: average_mean, INFORMATION: average_information}


class NetworkFilter:
    """The own drone's filter. `uav_names`: all drones (own included); estimates of other names are refused."""

    def __init__(
        self,
        own_name,
        uav_names,
        q,
        r,
        p0,
        averaging=INFORMATION,
        neighbour_timeout=2.0,
        max_extrapolation=1.0,
        gate=None,
        bounds=None,
        correction=KALMAN,
    ):
        if own_name not in uav_names:
            raise ValueError("own name %r is not in uav_names %r" % (own_name, list(uav_names)))
        if averaging not in AVERAGINGS:
            raise ValueError("averaging must be one of %s, got %r" % (AVERAGINGS, averaging))
        if correction not in CORRECTIONS:
            raise ValueError("correction must be one of %s, got %r" % (CORRECTIONS, correction))
        if not neighbour_timeout > 0.0 or not max_extrapolation >= 0.0:
            raise ValueError("neighbour_timeout must be > 0 and max_extrapolation >= 0")
        self.own_name = own_name
        self.uav_names = tuple(uav_names)
        self.averaging = averaging
        self.correction = correction
        self.neighbour_timeout = float(neighbour_timeout)
        self.max_extrapolation = float(max_extrapolation)
        self.gate = gate
        self.bounds = InputBounds() if bounds is None else bounds
        self.kf = ConstantVelocityKF(q, r, p0)
        self.neighbours = {}
        self.reset()

    def reset(self):
        """Forget everything (clear service, clock jump)."""
        self.kf.reset()
        self.valid = False
        self.stamp = float("-inf")
        self.spread = 0.0
        self.num_objects = 0
        self.num_measurements = 0
        self.num_unusable = 0
        self.jump_stamp = float("-inf")
        self.neighbours = {}
        self._kept = (self.kf.x.copy(), self.kf.P.copy())
        if self.gate is not None:
            self.gate.reset()

    # -- network ---------------------------------------------------------------------------------------------------
    def estimate(self):
        return SharedEstimate(
            self.own_name, self.stamp, self.kf.x, self.kf.P, self.valid, self.spread, self.num_objects
        )

    def set_neighbour(self, estimate):
        """Store a neighbour's latest estimate; returns None if stored, else the reason it was refused."""
        if estimate.name == self.own_name or estimate.name not in self.uav_names:
            return "unknown drone %r" % (estimate.name,)
        problem = problem_of(estimate, self.bounds)
        if problem is not None:
            return problem
        known = self.neighbours.get(estimate.name)
        if known is not None and estimate.stamp < known.stamp:
            return "older than the estimate already held"
        self.neighbours[estimate.name] = estimate
        return None

    def fresh_sources(self, t):
        """Estimates (own first) that may enter the prediction for time t."""
        candidates = [self.estimate()] if self.valid else []
        candidates.extend(self.neighbours[n] for n in sorted(self.neighbours))
        return [e for e in candidates if abs(t - e.stamp) <= self.neighbour_timeout and e.stamp >= self.jump_stamp]

    def prior(self, t, sources=None):
        """Averaged prediction (x, P) for time t, or None when no drone has a fresh estimate or the average is not
        usable."""
        sources = self.fresh_sources(t) if sources is None else sources
        if not sources:
            return None
        taus = np.clip([t - e.stamp for e in sources], 0.0, self.max_extrapolation)
        a = np.tile(np.eye(6), (len(sources), 1, 1))
        a[:, 0, 3] = a[:, 1, 4] = a[:, 2, 5] = taus
        states = np.matmul(a, np.array([e.x for e in sources])[:, :, None])[:, :, 0]
        covs = np.matmul(np.matmul(a, np.array([e.P for e in sources])), a.transpose(0, 2, 1))
        with np.errstate(all="ignore"):
            try:
                x, p = _AVERAGE[self.averaging](states, covs)
            except np.linalg.LinAlgError:
                return None
            p = symmetrise(p + self.kf.Q)
        return (x, p) if self._usable(x, p) else None

    # -- own measurement -------------------------------------------------------------------------------------------
    def correct(self, z, R, t, spread=0.0, num_objects=0, grown_from=None):
        """Fuse the own measurement z (3,) of covariance R (3x3) taken at time t; returns what was done (REJECT also
        for a measurement outside the input bounds and for an update that would leave the estimate unusable).
        grown_from: (z, R) of the part of the measurement made of the objects behind the estimate, when the caller's
        map grew; if that part passes the gate, the centroid moved because objects were added, and the estimate
        restarts at z (JUMP: the estimates from before leave the prediction) instead of waiting for the gate to
        confirm the jump. If it does not, the known objects moved: z is gated as any measurement."""
        z = np.asarray(z, dtype=float).reshape(3)
        R = symmetrise(np.asarray(R, dtype=float).reshape(3, 3))
        self._reset_if_unusable()
        bad = self.bounds.problem_of_position(z, "measurement") or self.bounds.problem_of_covariance(R, 3)
        if bad is not None or not np.isfinite(t):
            self.num_unusable += 1
            return REJECT
        sources = self.fresh_sources(t)
        prior = self.prior(t, sources)
        if prior is None and sources:
            self.num_unusable += 1  # the fresh estimates cannot be averaged: keep the own estimate
            return REJECT
        if prior is None:
            self._start_at(z, R, t)
            result = INITIALISED
        else:
            self.kf.x, self.kf.P = prior
            restart = grown_from is not None and self._passes(*grown_from)
            decision = JUMP if restart else ACCEPT
            if self.gate is not None and not restart:
                y, s = self.kf.innovation(z, R)
                decision = self.gate.test(z, H.dot(self.kf.x), s, R)
            if decision == REJECT:
                self.kf.x, self.kf.P = self._kept
                return REJECT
            if decision == JUMP:
                self._start_at(z if restart else self.gate.streak_mean(), R, t)
                if self.gate is not None:
                    self.gate.reset()
                self.jump_stamp = t
                result = JUMP
            else:
                with np.errstate(all="ignore"):
                    try:
                        if self.correction == INTERSECTION:
                            self.kf.update_intersection(z, R)
                        else:
                            self.kf.update(z, R)
                    except np.linalg.LinAlgError:
                        self.kf.P = np.full((6, 6), np.nan)  # found unusable just below: the estimate is kept
                result = ACCEPT
            if not self._usable(self.kf.x, self.kf.P):
                self.kf.x, self.kf.P = self._kept
                self.num_unusable += 1
                return REJECT
        self.stamp = float(t)
        self.valid = True
        self.spread = float(spread)
        self.num_objects = int(num_objects)
        self.num_measurements += 1
        self._kept = (self.kf.x.copy(), self.kf.P.copy())
        return result

    def propagate(self, now):
        """Follow the network without an own measurement: adopt the prediction from the fresh estimates when a
        neighbour holds newer information than the own estimate. Returns True if the estimate changed."""
        self._reset_if_unusable()
        newer = [
            e
            for e in self.neighbours.values()
            if self.stamp < e.stamp and now - e.stamp <= self.neighbour_timeout and e.stamp >= self.jump_stamp
        ]
        if not newer:
            return False
        t = max(e.stamp for e in newer)
        sources = self.fresh_sources(t)
        if not any(e.name != self.own_name for e in sources):
            return False
        prior = self.prior(t, sources)
        if prior is None:
            self.num_unusable += 1
            return False
        self.kf.x, self.kf.P = prior
        self._kept = (self.kf.x.copy(), self.kf.P.copy())
        neighbours = [e for e in sources if e.name != self.own_name]
        self.spread = float(np.mean([e.spread for e in neighbours]))
        self.num_objects = max(e.num_objects for e in neighbours)
        self.stamp = float(t)
        self.valid = True
        return True

    def _passes(self, z, R):
        """The measurement z of covariance R lies within the gate of the prediction in kf (no gate: True); the
        gate's streak is left as it is."""
        if self.gate is None:
            return True
        _, s = self.kf.innovation(np.asarray(z, dtype=float), np.asarray(R, dtype=float))
        return mahalanobis_squared(np.asarray(z, dtype=float) - H.dot(self.kf.x), s) <= self.gate.chi2

    def _usable(self, x, P):
        """Numerically usable, and the centroid within the position bounds."""
        return usable(x, P) and self.bounds.problem_of_position(x[:3]) is None

    def _reset_if_unusable(self):
        if not self._usable(self.kf.x, self.kf.P):
            self.reset()
            self.num_unusable += 1

    def _start_at(self, z, R, t):
        p = self.kf.p0 * np.eye(6)
        p[:3, :3] = R
        self.kf.reset(np.concatenate((z, np.zeros(3))), p)
        self._kept = (self.kf.x.copy(), self.kf.P.copy())

    def age(self, now):
        """Seconds since the newest information in the own estimate."""
        return now - self.stamp
