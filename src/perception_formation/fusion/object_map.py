"""Object map: each object tracked on its own, so the centroid does not depend on which objects are in view.

Each drone keeps a map built from its own detections only: per object a colour, a position estimate with its
covariance, and a hit count (confirmed after `confirm_hits` associated detections, so that a one-off false
positive never counts). Detections are associated by colour and Mahalanobis distance. Because every drone's map
holds only its own measurements, the maps shared by the drones are independent and are merged by adding
information (`merge_maps`); the centroid and its covariance come from the merged map (`map_centroid`).

The work per frame and per merge is bounded whatever arrives: a frame fuses at most `max_detections` detections,
the map holds at most `max_objects` tracks (new tracks beyond it are not started), and a merge takes at most
`max_objects` objects of every map, the most certain ones (`most_certain`).
"""

import numpy as np

from perception_formation.fusion.gating import mahalanobis_squared
from perception_formation.fusion.kalman import symmetrise

#: default caps on the work per frame and per merge (a real world holds tens of objects)
MAX_DETECTIONS = 256
MAX_OBJECTS = 64
I3 = np.eye(3)
I3.flags.writeable = False


class MapObject:
    __slots__ = ("id", "color", "position", "covariance", "hits", "confirmed", "first_seen", "last_seen")

    def __init__(self, id, color, position, covariance, hits=1, confirmed=False, first_seen=0.0, last_seen=0.0):
        self.id = int(id)
        self.color = str(color)
        self.position = np.array(position, dtype=float).reshape(3)
        self.covariance = np.array(covariance, dtype=float).reshape(3, 3)
        self.hits = int(hits)
        self.confirmed = bool(confirmed)
        self.first_seen = float(first_seen)
        self.last_seen = float(last_seen)


class ObjectMap:
    """gate_chi2: association gate; an object counts (is confirmed) after confirm_hits associated detections spread
    over at least confirm_time [s] (a false positive that moves with the drone, thesis Fig. 5.14, leaves the gate of
    a static object before that); process_noise [m^2/s]: how fast a static object's estimate may drift;
    tentative_timeout [s]: unconfirmed objects not seen again for this long are dropped; association_noise [m^2]:
    systematic error of one detection (drone localisation, a cube's side faces, a blob cut by the image border) that
    the camera-noise covariance lacks; it widens the association gate only, otherwise a track whose covariance has
    shrunk to millimetres after hundreds of hits would refuse a detection a few cm off and spawn a duplicate.
    max_detections: detections of one frame fused (the rest are dropped); max_objects: tracks held at most."""

    def __init__(
        self,
        gate_chi2,
        confirm_hits,
        confirm_time,
        process_noise,
        tentative_timeout,
        association_noise=0.0,
        max_detections=MAX_DETECTIONS,
        max_objects=MAX_OBJECTS,
    ):
        if not (
            gate_chi2 > 0.0
            and confirm_hits >= 1
            and confirm_time >= 0.0
            and process_noise >= 0.0
            and tentative_timeout > 0.0
            and association_noise >= 0.0
            and max_detections >= 1
            and max_objects >= 1
        ):
            raise ValueError(
                "gate_chi2 > 0, confirm_hits >= 1, confirm_time >= 0, process_noise >= 0 and "
                "tentative_timeout > 0, association_noise >= 0, max_detections >= 1 and max_objects >= 1 required"
            )
        self.gate_chi2 = float(gate_chi2)
        self.confirm_hits = int(confirm_hits)
        self.confirm_time = float(confirm_time)
        self.process_noise = float(process_noise)
        self.tentative_timeout = float(tentative_timeout)
        self.association_noise = float(association_noise) * np.eye(3)
        self.max_detections = int(max_detections)
        self.max_objects = int(max_objects)
        self.clear()

    def clear(self):
        self.objects = []
        self._next_id = 0
        self._stamp = None

    def confirmed(self):
        return [o for o in self.objects if o.confirmed]

    def add_detections(self, detections, stamp):
        """Associate and fuse one frame of detections: iterable of (colour, position (3,), covariance 3x3)."""
        dt = 0.0 if self._stamp is None else max(stamp - self._stamp, 0.0)
        self._stamp = stamp if self._stamp is None else max(self._stamp, stamp)
        if self.process_noise * dt > 0.0:
            drift = self.process_noise * dt * I3
            for o in self.objects:
                o.covariance = o.covariance + drift
        detections = [
            (c, np.asarray(z, dtype=float).reshape(3), np.asarray(r, dtype=float).reshape(3, 3))
            for c, z, r in list(detections)[: self.max_detections]
        ]
        pairs = self._gated_pairs(detections)
        used_d, used_k = set(), set()
        for _, _, d, k in sorted(pairs):  # confirmed objects first, so a stray new track cannot steal detections
            if d in used_d or k in used_k:
                continue
            used_d.add(d)
            used_k.add(k)
            self._fuse(self.objects[k], detections[d][1], detections[d][2], stamp)
        for d, (color, z, r) in enumerate(detections):
            if d not in used_d and len(self.objects) < self.max_objects:
                confirmed = self.confirm_hits <= 1 and self.confirm_time == 0.0
                self.objects.append(MapObject(self._next_id, color, z, r, 1, confirmed, stamp, stamp))
                self._next_id += 1
        self.objects = [o for o in self.objects if o.confirmed or stamp - o.last_seen <= self.tentative_timeout]

    def _gated_pairs(self, detections):
        """(unconfirmed, d2, detection, object) for every detection within the gate of an object of its colour;
        all squared Mahalanobis distances of the frame in one batched solve (SensFuse associates every frame)."""
        if not detections or not self.objects:
            return []
        same = np.array([[o.color == c for o in self.objects] for c, _, _ in detections])
        if not same.any():
            return []
        d_idx, k_idx = np.nonzero(same)
        z = np.array([z for _, z, _ in detections])
        r = np.array([r for _, _, r in detections])
        positions = np.array([o.position for o in self.objects])
        covs = np.array([o.covariance for o in self.objects])
        residuals = z[d_idx] - positions[k_idx]
        total = covs[k_idx] + r[d_idx] + self.association_noise
        d2 = np.einsum("ni,ni->n", residuals, np.linalg.solve(total, residuals[..., None])[..., 0])
        return [
            (not self.objects[k].confirmed, float(v), d, k)
            for d, k, v in zip(d_idx.tolist(), k_idx.tolist(), d2.tolist())
            if v <= self.gate_chi2
        ]

    def _fuse(self, obj, z, r, stamp):
        p = obj.covariance
        gain = np.linalg.solve(p + r, p).T
        ikh = I3 - gain
        obj.position = obj.position + gain.dot(z - obj.position)
        obj.covariance = symmetrise(ikh.dot(p).dot(ikh.T) + gain.dot(r).dot(gain.T))
        obj.hits += 1
        obj.last_seen = max(obj.last_seen, stamp)
        obj.confirmed = obj.confirmed or (
            obj.hits >= self.confirm_hits and obj.last_seen - obj.first_seen >= self.confirm_time
        )


def merge_maps(maps, gate_chi2, localisation_noise):
    """Merge the confirmed objects of independent maps (one list per drone) into one list of MapObject.

    Objects of the same colour within the gate are fused by adding information; two objects of the same map are
    never merged with each other (a drone's own map already separates them). localisation_noise [m^2] is added to
    every object's covariance first: each drone's map is offset by that drone's own localisation error, which the
    per-object covariance (camera noise only) does not contain.

    The maps are taken in order and each map's objects from the most certain one: an object joins the nearest
    cluster (squared Mahalanobis distance within the gate) of its colour that holds nothing of its own map yet, or
    starts a new one. The clusters a map can join do not change while that map is merged, so the distances of all
    its objects to all clusters are computed in one batch (SensFuse merges on every own frame)."""
    maps = [most_certain(objects, MAX_OBJECTS) for objects in maps]
    sizes = [len(objects) for objects in maps]
    if not sum(sizes):
        return []
    everything = [o for objects in maps for o in objects]
    source = np.repeat(np.arange(len(maps)), sizes)
    covs = np.array([o.covariance for o in everything]) + float(localisation_noise) * np.eye(3)
    # within each map the most certain object first (stable, as sorted() by trace)
    order = np.lexsort((covs[:, 0, 0] + covs[:, 1, 1] + covs[:, 2, 2], source))
    objects = [everything[i] for i in order]
    covs = covs[order]
    positions = np.array([o.position for o in objects])
    color_ids = {}
    obj_colors = np.array([color_ids.setdefault(o.color, len(color_ids)) for o in objects])
    obj_infos = np.linalg.inv(covs)
    obj_vectors = np.einsum("mij,mj->mi", obj_infos, positions)
    starts = np.cumsum([0] + [n for n in sizes if n])
    clusters = []  # per cluster: index of its first object; information matrices and vectors are rows below
    infos, vectors, hits = np.zeros((0, 3, 3)), np.zeros((0, 3)), []
    for first, end in zip(starts[:-1].tolist(), starts[1:].tolist()):
        members = slice(first, end)
        rows = _distances(positions[members], covs[members], obj_colors[members], obj_colors[clusters], infos, vectors)
        joined, joins, new = choose_clusters(rows, gate_chi2, first)
        if joined:  # each cluster is joined at most once per map: plain fancy-index updates are exact
            infos[joined] += obj_infos[joins]
            vectors[joined] += obj_vectors[joins]
            for k, i in zip(joined, joins):
                hits[k] += objects[i].hits
        if new:
            infos = np.concatenate([infos, obj_infos[new]])
            vectors = np.concatenate([vectors, obj_vectors[new]])
            clusters += new
            hits += [objects[i].hits for i in new]
    covs = np.linalg.inv(infos)
    covs = 0.5 * (covs + covs.transpose(0, 2, 1))
    centres = np.einsum("kij,kj->ki", covs, vectors)
    return [MapObject(k, objects[i].color, centres[k], covs[k], hits[k], True) for k, i in enumerate(clusters)]


def choose_clusters(rows, gate_chi2, first):
    """The clusters the objects of one map join (rows: objects x clusters, squared distances), as
    choose_one_by_one decides. When no two objects want the same cluster, their first choices are the answer and
    are taken in one vectorised step; otherwise one by one."""
    count = rows.shape[0]
    if not rows.shape[1]:
        return [], [], list(range(first, first + count))
    within = np.where(rows <= gate_chi2, rows, np.inf)
    best = rows.shape[1] - 1 - np.argmin(within[:, ::-1], axis=1)
    found = np.isfinite(within[np.arange(count), best])
    wanted = best[found].tolist()
    if len(set(wanted)) == len(wanted):
        objects = (np.flatnonzero(found) + first).tolist()
        return wanted, objects, (np.flatnonzero(~found) + first).tolist()
    return choose_one_by_one(rows, gate_chi2, first)


def choose_one_by_one(rows, gate_chi2, first):
    """merge_maps' rule: in the objects' order, each object joins the nearest cluster within the gate not taken by
    an earlier object of its map (of equally near ones the last). Returns (clusters joined, objects joining them,
    objects starting new clusters), objects numbered from `first`."""
    taken, joined, joins, new = set(), [], [], []
    for i, row in enumerate(rows.tolist(), first):
        best_k, best_d2 = None, gate_chi2
        for k, d2 in enumerate(row):
            if d2 <= best_d2 and k not in taken:
                best_k, best_d2 = k, d2
        if best_k is None:
            new.append(i)
        else:
            taken.add(best_k)
            joined.append(best_k)
            joins.append(i)
    return joined, joins, new


def _distances(positions, covs, obj_colors, cluster_colors, infos, vectors):
    """Squared Mahalanobis distances (objects x clusters), inf across colours; no columns without clusters."""
    if not len(cluster_colors):
        return np.zeros((len(obj_colors), 0))
    cluster_covs = np.linalg.inv(infos)
    centres = np.einsum("kij,kj->ki", cluster_covs, vectors)
    residuals = positions[:, None, :] - centres[None, :, :]
    total = cluster_covs[None, :, :, :] + covs[:, None, :, :]
    d2 = np.einsum("mki,mki->mk", residuals, np.linalg.solve(total, residuals[..., None])[..., 0])
    return np.where(obj_colors[:, None] == cluster_colors[None, :], d2, np.inf)


def most_certain(objects, limit):
    """At most `limit` of the objects, those of the smallest covariance trace (the order merge_maps visits)."""
    objects = list(objects)
    if len(objects) <= limit:
        return objects
    return sorted(objects, key=lambda o: np.trace(o.covariance))[:limit]


def counterparts(objects, earlier, gate_chi2):
    """For each object of `earlier` its counterpart in `objects` (same colour, squared Mahalanobis distance with the
    covariances added within the gate, each object of `objects` taken once, nearest pairs first), in the order of
    `earlier`; None when an earlier object has none."""
    pairs = []
    for i, old in enumerate(earlier):
        for k, new in enumerate(objects):
            if new.color == old.color:
                d2 = mahalanobis_squared(new.position - old.position, new.covariance + old.covariance)
                if d2 <= gate_chi2:
                    pairs.append((d2, i, k))
    found, taken = {}, set()
    for _, i, k in sorted(pairs):
        if i not in found and k not in taken:
            found[i] = objects[k]
            taken.add(k)
    return [found[i] for i in range(len(earlier))] if len(found) == len(earlier) else None


def map_centroid(objects):
    """Centroid (3,) of the objects and its covariance (sum of covariances / n^2); (None, None) if empty."""
    if not objects:
        return None, None
    n = len(objects)
    centroid = np.mean([o.position for o in objects], axis=0)
    covariance = np.sum([o.covariance for o in objects], axis=0) / float(n * n)
    return centroid, covariance
