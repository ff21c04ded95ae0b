"""What the mission knows of the team: each drone's latest odometry, estimate, claim and coverage summary, and what
they agree on.

Filled from rospy callbacks (any thread) and read by the mission's state machine; it only reads message fields, so
it is tested with plain stand-ins for the messages. A drone is reported dead once, with the time it was last heard,
when its claims stop for SILENCE_S: its MotionOptimizer claims only while it has fresh odometry, so a drone whose
autopilot died falls silent there, while its SensFuse and coverage timers may go on publishing a frozen estimate and
map (the drones themselves take their live team from the claims too). A drone that never claimed is dead when its
estimates stop.
"""

import math
import threading
import time

import numpy as np

from perception_formation.fusion.team_alignment import offsets_from, team_transforms

#: [m] the drones' fused centroids agree when each lies within this of their mean.
AGREEMENT_RADIUS_M = 0.3
#: [s] a drone heard before and silent this long (no claim, or no estimate before its first claim: they come at 5
#: and 10 Hz) has died.
SILENCE_S = 3.0


class TeamView:
    """The latest odometry, fused estimate and formation claim of every drone.

    `alignment` (inlier_radius, min_shared, max_offset), when the drones' SensFuse aligns the neighbours' maps: each
    drone's estimate is then in its own frame (GPS puts them metres apart), so estimates are compared after
    shifting each into the first living drone's frame by the offset of its shared map (fusion.map_alignment, as
    SensFuse finds it). None: one common frame."""

    def __init__(self, uavs, clock=time.monotonic, alignment=None):
        self.uavs = list(uavs)
        self.clock = clock
        self.alignment = alignment
        self.frame_offsets = {}  # uav -> (2,) that takes its frame into the reference drone's, of the last agreement
        self.lock = threading.Lock()
        self.position = {}
        self.estimate = {}
        self.claim = {}
        self.coverage = {}  # uav -> its latest CoverageSummary (coverage search mode)
        self.last_heard = {}  # uav -> clock() of its newest claim (of its newest estimate before its first claim)
        self.claimed = set()  # drones a claim has come from
        self.dead = {}  # uav -> last heard, of the drones reported dead

    def on_odometry(self, uav, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.position[uav] = np.array([p.x, p.y, p.z])

    def on_estimate(self, uav, msg):
        with self.lock:
            self.estimate[uav] = msg
            if uav not in self.claimed:
                self.last_heard[uav] = self.clock()

    def on_claim(self, uav, msg):
        with self.lock:
            self.claim[uav] = msg
            self.claimed.add(uav)
            self.last_heard[uav] = self.clock()

    def on_coverage(self, uav, msg):
        with self.lock:
            self.coverage[uav] = msg

    def coverage_fractions(self):
        """{uav: share of the search region its merged coverage map has seen} of the drones that shared one."""
        with self.lock:
            return {u: float(m.coverage_fraction) for u, m in self.coverage.items()}

    def coverage_complete(self, epoch_at_least=0):
        """Every living drone's latest coverage summary, of plan epoch >= `epoch_at_least`, says complete."""
        alive = self.alive()
        with self.lock:
            return bool(alive) and all(
                u in self.coverage and self.coverage[u].complete and self.coverage[u].epoch >= epoch_at_least
                for u in alive
            )

    def coverage_epoch(self):
        """The highest plan epoch any drone shared (0 before a summary)."""
        with self.lock:
            return max([int(m.epoch) for m in self.coverage.values()] or [0])

    def newly_dead(self, silence=SILENCE_S):
        """[(uav, last heard)] of the drones heard before and silent for more than `silence`, each reported once;
        a drone heard again is alive again (and reported again should it fall silent once more)."""
        now = self.clock()
        out = []
        with self.lock:
            for uav in self.uavs:
                heard = self.last_heard.get(uav)
                if heard is None:
                    continue
                if now - heard > silence:
                    if uav not in self.dead:
                        self.dead[uav] = heard
                        out.append((uav, heard))
                elif uav in self.dead and heard > self.dead[uav]:
                    del self.dead[uav]
        return out

    def died(self):
        """{uav: last heard} of the drones dead at the moment."""
        with self.lock:
            return dict(self.dead)

    def missing_odometry(self):
        """The drones no odometry has come from yet."""
        with self.lock:
            return [u for u in self.uavs if u not in self.position]

    def heights(self, uavs=None):
        """Latest height [m] of each drone (of `uavs`) with odometry."""
        with self.lock:
            return [float(p[2]) for u, p in self.position.items() if uavs is None or u in uavs]

    def slot_errors(self):
        """Horizontal distance of each drone to the slot it claims (None when unknown)."""
        errors = {}
        with self.lock:
            for uav in self.uavs:
                claim, pos = self.claim.get(uav), self.position.get(uav)
                if claim is None or pos is None or claim.slot_index < 0:
                    errors[uav] = None
                    continue
                errors[uav] = math.hypot(pos[0] - claim.slot_position.x, pos[1] - claim.slot_position.y)
        return errors

    def all_in_slots(self, tolerance):
        """Every living drone within `tolerance` [m] of its claimed slot."""
        alive = self.alive()
        return all(e is not None and e < tolerance for u, e in self.slot_errors().items() if u in alive)

    def estimates(self):
        """The latest estimate of every drone not dead at the moment (a dead drone's last one is frozen)."""
        with self.lock:
            return {u: e for u, e in self.estimate.items() if u not in self.dead}

    def alive(self):
        with self.lock:
            return [u for u in self.uavs if u not in self.dead]

    def agreed_estimate(self):
        """(centre [x, y], number of objects) agreed by every drone, or None while they do not agree. An ageing
        estimate counts: the objects are static, and nobody seeing one at the moment does not make it wrong. With
        alignment the centre is in the first living drone's frame (in_frames gives it in each drone's)."""
        estimates = self.estimates()
        if len(estimates) < len(self.alive()) or not estimates or not all(e.valid for e in estimates.values()):
            return None
        offsets = self._offsets(estimates)
        if offsets is None:
            return None
        points = np.array([[e.position.x, e.position.y] for e in estimates.values()]) + np.array(
            [offsets[u] for u in estimates]
        )
        centre = points.mean(axis=0)
        if float(np.max(np.linalg.norm(points - centre, axis=1))) > AGREEMENT_RADIUS_M:
            return None
        return centre, min(e.num_objects for e in estimates.values())

    def unaligned_estimate(self):
        """(centre [x, y], spread radius) of the first living drone's valid estimate in its own frame, when the drones'
        maps are aligned (`alignment`) and some drone's map shares too few objects with it to tell its offset; else
        None. Each drone's estimate then still counts its neighbours' objects where they lie in their own frames: an
        approximate centre (within the offsets) of the objects all drones know, but no agreement."""
        estimates = self.estimates()
        if self.alignment is None or len(estimates) < len(self.alive()) or not estimates:
            return None
        if not all(e.valid for e in estimates.values()) or self._offsets(estimates) is not None:
            return None
        first = estimates[list(estimates)[0]]
        spread = first.spread_radius if math.isfinite(first.spread_radius) else 0.0
        return (first.position.x, first.position.y), spread

    def _offsets(self, estimates):
        """{uav: offset of its frame to the reference drone's (the first)}, zeros without alignment; None when a
        drone's map cannot be aligned to the reference's, directly or through the others' (fusion.team_alignment,
        as SensFuse aligns them)."""
        names = list(estimates)
        if self.alignment is None:
            return {u: np.zeros(2) for u in names}

        def confirmed(msg):
            return [(o.color, (o.position.x, o.position.y)) for o in msg.objects if o.confirmed]

        chains = team_transforms({u: confirmed(estimates[u]) for u in names}, names[0], *self.alignment)
        if any(u not in chains for u in names[1:]):
            return None
        offsets = dict(offsets_from(chains), **{names[0]: np.zeros(2)})
        with self.lock:
            self.frame_offsets = offsets
        return offsets

    def in_frames(self, centre):
        """{uav: `centre` (given in the reference drone's frame, as agreed_estimate returns it) in its own frame}."""
        with self.lock:
            offsets = dict(self.frame_offsets)
        return {u: np.asarray(centre, dtype=float)[:2] - offsets.get(u, np.zeros(2)) for u in self.uavs}

    def spread_radius(self):
        """[m] the largest horizontal spread of the objects around the centroid among the living drones' valid
        estimates (0 without one)."""
        spreads = [e.spread_radius for e in self.estimates().values() if e.valid and math.isfinite(e.spread_radius)]
        return max(spreads) if spreads else 0.0

    def objects_known(self):
        """The smallest number of objects any drone's valid estimate rests on (0 while one has none)."""
        estimates = self.estimates()
        if len(estimates) < len(self.alive()) or not estimates:
            return 0
        return min(e.num_objects if e.valid else 0 for e in estimates.values())

    def progress(self):
        """One line: each drone's object count ('-' without a valid estimate) and distance to its slot."""
        errors = self.slot_errors()
        estimates = self.estimates()
        objects = ",".join(
            str(estimates[u].num_objects) if u in estimates and estimates[u].valid else "-" for u in self.uavs
        )
        slots = " ".join("%s:%s" % (u, "-" if errors[u] is None else "%.2fm" % errors[u]) for u in self.uavs)
        died = self.died()
        dead = "".join(" %s died at t=%.1f s" % (u, died[u]) for u in self.uavs if u in died)
        fractions = self.coverage_fractions()
        coverage = ""
        if fractions:
            shares = ",".join("%d%%" % math.floor(100.0 * fractions[u]) if u in fractions else "-" for u in self.uavs)
            coverage = " coverage[%s]" % shares
        return "objects[%s]%s slot distance %s%s" % (objects, coverage, slots, dead)
