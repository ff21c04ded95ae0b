"""One drone's complete SensFuse pipeline, ROS-free: detections + neighbours' estimates -> estimate and goal.

Two modes decide what the centroid is made of:
- CENTROID_MEMORY (thesis): the centroid of what is visible in each frame is filtered by the network filter, the
  filtered centroids go into a FIFO memory, and the goal is the memory mean. Biased when drones see different
  subsets of the objects.
- OBJECT_MAP: every object is tracked in an own map; the maps shared by the drones are merged, and the centroid of
  the merged map is the measurement of the network filter, whose estimate is the goal. With `alignment` on, each
  neighbour's map and shared estimate are first moved into the own frame by the transform fusion.map_alignment
  finds from the objects both drones have (GPS offsets between drones, heading differences).
"""

import collections

import numpy as np

from perception_formation.fusion.centroid_memory import CentroidMemory, frame_centroid
from perception_formation.fusion.formation_radius import FormationRadius, spread_radius
from perception_formation.fusion.gating import JUMP, REJECT, JumpConfirmingGate
from perception_formation.fusion.map_alignment import DEFAULTS as ALIGNMENT_DEFAULTS
from perception_formation.fusion.network_filter import INFORMATION, INTERSECTION, KALMAN, NetworkFilter, SharedEstimate
from perception_formation.fusion.object_map import MapObject, ObjectMap, counterparts, map_centroid, merge_maps
from perception_formation.fusion.team_alignment import TeamAlignment

CENTROID_MEMORY = "centroid_memory"
OBJECT_MAP = "object_map"
MODES = (CENTROID_MEMORY, OBJECT_MAP)


#: default process noise q [m^2 per step] of the network filter per mode (the thesis' 0.1 for centroid_memory).
PROCESS_NOISE = {CENTROID_MEMORY: 0.1, OBJECT_MAP: 1e-3}
#: centroid_memory: the frame centroid's measurement noise [m^2] (the thesis' r = 5). The centroid of what is
#: visible jumps whenever the visible subset changes, which only a large value absorbs.
MEASUREMENT_NOISE = 5.0
#: how the network filter fuses the mode's measurement: the frame centroid is independent of the neighbours'
#: estimates (Kalman update, the thesis); the merged map's centroid already holds the neighbours' maps that their
#: estimates were made of (covariance intersection, so it is not counted twice; docs/fusion.md).
CORRECTION = {CENTROID_MEMORY: KALMAN, OBJECT_MAP: INTERSECTION}
#: object_map: noise [m^2] added to the map centroid's own covariance, which already describes the measurement,
#: so it only needs to be small (docs/fusion.md).
ADDED_NOISE = 1e-3


#: every tunable of the pipeline and its default (the nodelet's parameters map 1:1 onto these and take these
#: defaults); q None = the mode's PROCESS_NOISE. measurement_noise is used in centroid_memory mode only,
#: added_noise in object_map mode only. bounds: the InputBounds of the network filter and the caps of the own map
#: (None = InputBounds' defaults).
DEFAULTS = dict(
    mode=OBJECT_MAP,
    averaging=INFORMATION,
    q=None,
    measurement_noise=MEASUREMENT_NOISE,
    added_noise=ADDED_NOISE,
    p0=1.0,
    memory_size=20,
    neighbour_timeout=2.0,
    max_extrapolation=1.0,
    gate_chi2=16.27,
    confirm_count=10,
    confirm_hits=5,
    confirm_time=1.0,
    object_process_noise=1e-4,
    localisation_noise=0.0625,
    association_noise=0.0025,
    max_object_height=1.5,
    tentative_timeout=2.0,
    min_radius=4.0,
    radius_scale=0.5,
    bounds=None,
    **ALIGNMENT_DEFAULTS,
)


def _rotation3(transform):
    """The 3x3 rotation of a horizontal map_alignment.Transform."""
    R = np.eye(3)
    R[:2, :2] = transform.rotation
    return R


def _moved_state(transform, x, P):
    """A shared estimate's state (position, velocity) and 6x6 covariance in the own frame."""
    R = _rotation3(transform)
    x = np.r_[R @ x[:3], R @ x[3:6]]
    x[:2] += transform.t
    T = np.kron(np.eye(2), R)
    P = T @ P @ T.T
    return x, 0.5 * (P + P.T)


class FusionConfig:
    """All tunables of the pipeline, as attributes: DEFAULTS overridden by the keyword arguments."""

    def __init__(self, **values):
        unknown = sorted(set(values) - set(DEFAULTS))
        if unknown:
            raise TypeError("unknown FusionConfig field(s): %s" % ", ".join(unknown))
        for name, default in DEFAULTS.items():
            setattr(self, name, values.get(name, default))
        if self.mode not in MODES:
            raise ValueError("mode must be one of %s, got %r" % (MODES, self.mode))
        if self.q is None:
            self.q = PROCESS_NOISE[self.mode]


class FusedGoal:
    """What the fused estimate tells the formation: valid, centroid (3,) and its 3x3 covariance, formation radius,
    number of objects behind it."""

    __slots__ = ("valid", "centroid", "covariance", "radius", "num_objects")

    def __init__(self, valid, centroid, covariance, radius, num_objects):
        self.valid = valid
        self.centroid = centroid
        self.covariance = covariance
        self.radius = radius
        self.num_objects = num_objects


class CentroidFusion:
    def __init__(self, own_name, uav_names, config):
        self.config = config
        self.filter = NetworkFilter(
            own_name,
            uav_names,
            config.q,
            self.extra_noise,
            config.p0,
            config.averaging,
            config.neighbour_timeout,
            config.max_extrapolation,
            JumpConfirmingGate(config.gate_chi2, config.confirm_count),
            config.bounds,
            CORRECTION[config.mode],
        )
        self.memory = CentroidMemory(config.memory_size)
        self.spreads = collections.deque(maxlen=config.memory_size)
        self.map = ObjectMap(
            config.gate_chi2,
            config.confirm_hits,
            config.confirm_time,
            config.object_process_noise,
            config.tentative_timeout,
            config.association_noise,
            self.filter.bounds.max_detections,
            self.filter.bounds.max_objects,
        )
        self.radius = FormationRadius(config.min_radius, config.radius_scale)
        self.alignment = (
            TeamAlignment(
                own_name,
                inlier_radius=config.align_inlier_radius,
                min_shared=config.align_min_shared,
                max_offset=config.align_max_offset,
                max_step=config.align_max_step,
                max_rotation=config.align_max_rotation,
            )
            if config.alignment and config.mode == OBJECT_MAP
            else None
        )
        self.neighbour_objects = {}  # name -> (stamp, [MapObject]) as the neighbour sent them (its own frame)
        self.last_map_info = float("-inf")
        self.map_behind_estimate = []  # object_map: the merged map of the last measurement the filter took
        self.largest_map_behind = 0  # object_map: the most objects a map the filter took held (since the last clear)
        self.rejected = 0
        self.rejected_airborne = 0  # detections too high above the ground to be an object lying on it

    def clear(self):
        """Forget estimate, memory, map and neighbours (clear service, clock jump)."""
        self.filter.reset()
        self.memory.clear()
        self.spreads.clear()
        self.map.clear()
        if self.alignment is not None:
            self.alignment.clear()
        self.neighbour_objects = {}
        self.last_map_info = float("-inf")
        self.map_behind_estimate = []
        self.largest_map_behind = 0

    def retune(self, config):
        """Apply a FusionConfig's in-flight tunables (gate, timeouts, noises, averaging) and keep the estimate, the
        map and the neighbours; ValueError, and nothing changed, when a part refuses the config."""
        CentroidFusion(self.filter.own_name, self.filter.uav_names, config)  # every part's checks, on a copy
        f = self.filter
        f.averaging, f.neighbour_timeout = config.averaging, float(config.neighbour_timeout)
        f.max_extrapolation = float(config.max_extrapolation)
        f.kf.q = float(config.q)
        f.kf.Q = f.kf.q * np.eye(6)
        f.gate = JumpConfirmingGate(config.gate_chi2, config.confirm_count)
        self.map.gate_chi2 = float(config.gate_chi2)
        self.config = config

    @property
    def extra_noise(self):
        """The variance [m^2] the mode adds (times I3) to its measurement's covariance: the frame centroid's
        measurement noise (centroid_memory) or the small added noise of the map centroid (object_map)."""
        c = self.config
        return c.measurement_noise if c.mode == CENTROID_MEMORY else c.added_noise

    # -- inputs ----------------------------------------------------------------------------------------------------
    def add_neighbour(self, estimate, objects=()):
        """A neighbour's shared estimate (SharedEstimate) and its own map's objects; None or why refused. With
        alignment, its estimate enters the filter moved into the own frame."""
        confirmed = [o for o in objects if o.confirmed]
        if self.alignment is not None:
            own = [(o.color, o.position) for o in self.map.confirmed()]
            maps = {n: [(o.color, o.position) for o in objects] for n, (_, objects) in self.neighbour_objects.items()}
            maps[estimate.name] = [(o.color, o.position) for o in confirmed]
            transform = self.alignment.update_team(estimate.name, own, maps, estimate.stamp)
            if not transform.is_identity():
                x, P = _moved_state(transform, estimate.x, estimate.P)
                estimate = SharedEstimate(
                    estimate.name, estimate.stamp, x, P, estimate.valid, estimate.spread, estimate.num_objects
                )
        problem = self.filter.set_neighbour(estimate)
        if problem is None:
            self.neighbour_objects[estimate.name] = (estimate.stamp, confirmed)
        return problem

    def add_detections(self, detections, stamp):
        """One own camera frame: list of (colour, position (3,), covariance 3x3), possibly empty. Returns the
        network filter's decision, or None when there was nothing to fuse."""
        grounded = [d for d in detections if d[1][2] <= self.config.max_object_height]
        self.rejected_airborne += len(detections) - len(grounded)
        detections = grounded
        if self.config.mode == CENTROID_MEMORY:
            return self._memory_frame(detections, stamp)
        if detections:
            self.map.add_detections(detections, stamp)
            if self.map.confirmed():
                self.last_map_info = max(self.last_map_info, stamp)
        return self._map_measurement(stamp)

    def tick(self, now):
        """Periodic step (publish rate): follow the network when there is no own new information."""
        if self.filter.propagate(now) and self.config.mode == CENTROID_MEMORY:
            self.memory.push(self.filter.kf.x[:3], self.filter.kf.P[:3, :3])
            self.spreads.append(self.filter.spread)

    # -- centroid_memory mode --------------------------------------------------------------------------------------
    def _memory_frame(self, detections, stamp):
        if not detections:
            return None
        positions = np.array([z for _, z, _ in detections], dtype=float)
        z, cov = frame_centroid(positions, [r for _, _, r in detections])
        spread = spread_radius(positions, z)
        result = self.filter.correct(z, cov + self.extra_noise * np.eye(3), stamp, spread, len(detections))
        if result == REJECT:
            self.rejected += 1
            return result
        if result == JUMP:
            self.memory.clear()
            self.spreads.clear()
        self.memory.push(self.filter.kf.x[:3], self.filter.kf.P[:3, :3])
        self.spreads.append(spread)
        return result

    # -- object_map mode -------------------------------------------------------------------------------------------
    def merged_map(self):
        """Own confirmed objects merged with every neighbour's last shared map. The objects are static, so a
        neighbour's map stays valid knowledge when its messages pause (a lossy link, a failed drone); dropping it
        after the estimate timeout would make the object count, and with it the centroid, flicker."""
        maps = [self.map.confirmed()]
        for name in sorted(self.neighbour_objects):
            _, objects = self.neighbour_objects[name]
            if objects:
                maps.append(self._aligned(name, objects))
        return merge_maps(maps, self.config.gate_chi2, self.config.localisation_noise)

    def _aligned(self, name, objects):
        """The neighbour's objects in the own frame (as they are without alignment or transform)."""
        transform = self.alignment.transform(name) if self.alignment is not None else None
        if transform is None or transform.is_identity():
            return objects
        R = _rotation3(transform)
        return [
            MapObject(
                o.id,
                o.color,
                np.r_[transform.apply(o.position[:2]), o.position[2]],
                R @ o.covariance @ R.T,
                o.hits,
                o.confirmed,
                o.first_seen,
                o.last_seen,
            )
            for o in objects
        ]

    def _map_measurement(self, stamp):
        newest = self.last_map_info
        for t, objects in self.neighbour_objects.values():
            if objects and abs(stamp - t) <= self.config.neighbour_timeout:
                newest = max(newest, t)
        if newest <= self.filter.stamp or not np.isfinite(newest):
            return None
        merged = self.merged_map()
        z, cov = map_centroid(merged)
        if z is None:
            return None
        spread = spread_radius([o.position for o in merged], z)
        grown_from = self._grown_from(merged)
        result = self.filter.correct(z, cov + self.extra_noise * np.eye(3), newest, spread, len(merged), grown_from)
        if result == REJECT:
            self.rejected += 1
        else:
            self.map_behind_estimate = merged
            self.largest_map_behind = max(self.largest_map_behind, len(merged))
        return result

    def _grown_from(self, merged):
        """When the merged map holds more objects than the one behind the estimate and each of those has its
        counterpart in it: the centroid and covariance of the counterparts (what the measurement would be without
        the added objects, for NetworkFilter.correct's grown_from); else None. While the map grows during the
        search, each new object moves the centroid out of the gate, which used to reject confirm_count frames. Only a
        map larger than any the filter took counts: a merged map whose count flickers (two clusters near the merge
        gate, e.g. an unaligned neighbour's duplicate) would otherwise restart the estimate at every flicker; it is
        gated as before."""
        behind = self.map_behind_estimate
        if not behind or len(merged) <= max(len(behind), self.largest_map_behind):
            return None
        known = counterparts(merged, behind, self.config.gate_chi2)
        if known is None:
            return None
        z, cov = map_centroid(known)
        return z, cov + self.extra_noise * np.eye(3)

    # -- outputs ---------------------------------------------------------------------------------------------------
    def estimate(self):
        return self.filter.estimate()

    def shared_objects(self):
        """The own map (own measurements only), what the drone shares."""
        return list(self.map.objects) if self.config.mode == OBJECT_MAP else []

    def goal(self):
        f = self.filter
        if self.config.mode == CENTROID_MEMORY:
            if len(self.memory) == 0:
                return FusedGoal(False, None, None, self.radius(0.0), 0)
            spread = max(self.spreads) if self.spreads else 0.0
            return FusedGoal(True, self.memory.mean(), self.memory.covariance(), self.radius(spread), f.num_objects)
        if not f.valid:
            return FusedGoal(False, None, None, self.radius(0.0), 0)
        return FusedGoal(True, f.kf.x[:3].copy(), f.kf.P[:3, :3].copy(), self.radius(f.spread), f.num_objects)
