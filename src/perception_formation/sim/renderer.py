"""A cheap RGB-D renderer for a camera over a grass plane with coloured objects.

The ground is a plane, so its image is a homography of a tileable grass texture (one cv2.warpPerspective) and
its inverse depth is affine in the pixel coordinates. The homography is shifted by whole texture periods so that the
frame's footprint lies inside a 2x2 tiling of the texture; there the warp reads no border, and BORDER_REPLICATE
gives the same pixels at about half the cost of BORDER_WRAP's per-pixel path (docs/performance.md, item 13). A
footprint that does not fit (the horizon in view, a very high camera) keeps BORDER_WRAP.

Objects are convex prisms (cubes, square and disc plates): every visible face is projected and filled with
cv2.fillPoly where it is nearer than what the depth image holds (a z-buffer); its inverse depth is again affine in
(u, v) over the face, so depth is exact for the geometry. Noise comes from precomputed banks, so a 640x480 frame
costs a few milliseconds.

The grass is kept dark and green (V <= GRASS_MAX_VALUE, hue about 35-60 on the OpenCV scale) so that no grass
pixel can pass any of the blob detector's HSV ranges (they all need V >= 177).
"""

import functools
import math

import cv2
import numpy as np

#: Brightest grass value (0-255): well below the V >= 177 every HSV colour range needs, even with image noise.
GRASS_MAX_VALUE = 140
#: Grass texture: TEXTURE_SIZE px square, TEXTURE_RESOLUTION metres per texel, tiled over the plane.
TEXTURE_SIZE = 1024
TEXTURE_RESOLUTION = 0.01
#: Shading of faces under a sun from above: top faces full, side faces darker with their orientation.
TOP_SHADE = 1.0
SIDE_SHADE_MIN, SIDE_SHADE_MAX = 0.55, 0.8
NEAR_PLANE = 0.05
NOISE_BANK_SIZE = 8

#: Rotation from the fcu (x forward, y left, z up) to a downward optical frame (z down, x right, y back):
#: the top of the image looks forward.
R_FCU_OPTICAL_DOWN = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


@functools.lru_cache(maxsize=4)
def make_grass_texture(seed, size=TEXTURE_SIZE):
    """A seamless (periodic) grass texture, RGB uint8, dark green with patches and blade-scale detail.

    Cached per seed (the renderer only reads it): building it costs about half a second.
    """
    rng = np.random.default_rng(seed)
    freq_y = np.fft.fftfreq(size)[:, None]
    freq_x = np.fft.fftfreq(size)[None, :]
    radius = np.sqrt(freq_x**2 + freq_y**2)

    def band(scale):
        spectrum = np.fft.fft2(rng.standard_normal((size, size)))
        field = np.real(np.fft.ifft2(spectrum * np.exp(-((radius * scale) ** 2))))
        return (field - field.mean()) / (field.std() + 1e-12)

    patches = band(40.0)  # ~0.4 m patches of lighter and darker grass
    detail = band(2.0)  # blade-scale detail
    dry = band(15.0)  # yellowish dry spots
    value = np.clip(95.0 + 18.0 * patches + 14.0 * detail, 40.0, GRASS_MAX_VALUE)
    hue = np.clip(45.0 + 5.0 * dry + 2.0 * detail, 34.0, 60.0)  # OpenCV hue of green-yellow
    sat = np.clip(150.0 + 25.0 * patches - 15.0 * dry, 90.0, 220.0)
    hsv = np.stack([hue, sat, value], axis=2).astype(np.uint8)
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)


@functools.lru_cache(maxsize=4)
def tiled_grass_texture(seed):
    """make_grass_texture(seed) tiled 2x2: a footprint up to one period wide always fits inside it once shifted."""
    return np.ascontiguousarray(np.tile(make_grass_texture(seed), (2, 2, 1)))


def footprint_shift(h_img_tex, corners, period, size):
    """(h shifted by whole periods, True) when every pixel of the image maps inside [0, size) texels with it; else
    (h_img_tex, False). `corners` (3 x 4, homogeneous) are the image's corner pixels: the ground's image of the
    rectangle is the convex quadrilateral of theirs when all four see the plane in front of the camera."""
    c = h_img_tex @ corners
    if not np.all(c[2] > 1e-9):
        return h_img_tex, False
    x, y = c[0] / c[2], c[1] / c[2]
    # one texel of margin on each side for warpPerspective's rounding to the nearest texel
    sx = math.floor((float(x.min()) - 1.0) / period) * period
    sy = math.floor((float(y.min()) - 1.0) / period) * period
    if float(x.max()) - sx > size - 2.0 or float(y.max()) - sy > size - 2.0:
        return h_img_tex, False
    shift = np.array([[1.0, 0.0, -sx], [0.0, 1.0, -sy], [0.0, 0.0, 1.0]])
    return shift @ h_img_tex, True


def _inverse3(m):
    """Inverse of a 3x3 matrix by its adjugate (np.linalg.inv costs far more on tiny matrices)."""
    a, b, c = m[0]
    d, e, f = m[1]
    g, h, i = m[2]
    co_a, co_b, co_c = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co_a + b * co_b + c * co_c
    adj = np.array(
        [
            [co_a, c * h - b * i, b * f - c * e],
            [co_b, a * i - c * g, c * d - a * f],
            [co_c, b * g - a * h, a * e - b * d],
        ]
    )
    return adj / det


class Face:
    """A planar convex polygon in the world with a flat RGB colour (0-255)."""

    __slots__ = ("vertices", "color")

    def __init__(self, vertices, color):
        self.vertices = np.asarray(vertices, dtype=float)
        self.color = tuple(float(c) for c in color)


def object_faces(obj):
    """Faces of a world object (WorldObject) with shading: the top and the sides above the ground."""
    outline = obj.footprint()
    top_z = obj.top_z
    bottom_z = max(0.0, obj.position[2] - 0.5 * obj.thickness)
    base = np.array(obj.color_u8, dtype=float)
    faces = [Face(np.column_stack([outline, np.full(len(outline), top_z)]), base * TOP_SHADE)]
    if top_z - bottom_z > 1e-3:
        n = len(outline)
        for i in range(n):
            a, b = outline[i], outline[(i + 1) % n]
            edge = b - a
            normal_angle = math.atan2(-edge[0], edge[1])  # outward normal of a counter-clockwise outline
            shade = SIDE_SHADE_MIN + (SIDE_SHADE_MAX - SIDE_SHADE_MIN) * 0.5 * (1.0 + math.cos(normal_angle - 0.8))
            quad = [[a[0], a[1], top_z], [a[0], a[1], bottom_z], [b[0], b[1], bottom_z], [b[0], b[1], top_z]]
            faces.append(Face(quad, base * shade))
    return faces


class CameraPose:
    """Pose of an optical frame in the world: `rotation` maps optical vectors to world vectors."""

    def __init__(self, position, rotation):
        self.position = np.asarray(position, dtype=float)
        self.rotation = np.asarray(rotation, dtype=float)

    @classmethod
    def from_body(cls, body_position, body_rotation, offset_fcu, rotation_fcu_optical=R_FCU_OPTICAL_DOWN):
        body_rotation = np.asarray(body_rotation, dtype=float)
        position = np.asarray(body_position, float) + body_rotation @ np.asarray(offset_fcu, float)
        return cls(position, body_rotation @ rotation_fcu_optical)


class RGBDRenderer:
    """Renders colour (rgb8) and depth (uint16 mm, 0 = no data) images of a world from a camera pose."""

    def __init__(
        self, world, sensor, image_sigma=2.0, depth_sigma0=None, depth_sigma_k=None, missing_depth_fraction=0.01, seed=0
    ):
        self.sensor = sensor
        self.width, self.height = sensor.width, sensor.height
        self.k = np.array([[sensor.fx, 0.0, sensor.cx], [0.0, sensor.fy, sensor.cy], [0.0, 0.0, 1.0]])
        self.depth_sigma0 = sensor.depth_sigma0 if depth_sigma0 is None else float(depth_sigma0)
        self.depth_sigma_k = sensor.depth_sigma_k if depth_sigma_k is None else float(depth_sigma_k)
        if image_sigma < 0 or self.depth_sigma0 < 0 or self.depth_sigma_k < 0:
            raise ValueError("noise sigmas must be >= 0")
        if not 0.0 <= missing_depth_fraction < 1.0:
            raise ValueError("missing_depth_fraction must be in [0, 1), got %r" % missing_depth_fraction)
        self.rng = np.random.default_rng(seed)
        self.texture_period = make_grass_texture(world.grass_seed).shape[1]
        self.texture = tiled_grass_texture(world.grass_seed)
        w, h = self.width - 1.0, self.height - 1.0
        self.corners = np.array([[0.0, w, w, 0.0], [0.0, 0.0, h, h], [1.0, 1.0, 1.0, 1.0]])
        self.faces = [f for obj in world.objects for f in object_faces(obj)]
        if self.faces:
            self.all_vertices = np.concatenate([f.vertices for f in self.faces])
            self.face_starts = np.cumsum([0] + [len(f.vertices) for f in self.faces[:-1]])
            self.face_origins = np.array([f.vertices[0] for f in self.faces])
            self.face_normals = np.array(
                [np.cross(f.vertices[1] - f.vertices[0], f.vertices[2] - f.vertices[0]) for f in self.faces]
            )
        self.xn = ((np.arange(self.width, dtype=np.float32) - sensor.cx) / sensor.fx)[None, :]
        self.yn = ((np.arange(self.height, dtype=np.float32) - sensor.cy) / sensor.fy)[:, None]
        shape = (self.height, self.width)
        # image noise as two saturating uint8 images (add the positive part, subtract the negative part)
        self.image_noise = []
        for _ in range(NOISE_BANK_SIZE if image_sigma > 0 else 0):
            n = np.clip(np.round(self.rng.standard_normal(shape + (3,)) * image_sigma), -255, 255)
            self.image_noise.append((np.maximum(n, 0).astype(np.uint8), np.maximum(-n, 0).astype(np.uint8)))
        self.depth_noise = [self.rng.standard_normal(shape).astype(np.float32) for _ in range(NOISE_BANK_SIZE)]
        self.present = [
            np.where(self.rng.random(shape) < missing_depth_fraction, 0, 255).astype(np.uint8)
            for _ in range(NOISE_BANK_SIZE)
        ]
        self._scratch = np.empty(shape, np.float32)

    # -- rendering -------------------------------------------------------------------------------------------------
    def render(self, pose, noise=True, camera_faces=()):
        """(rgb uint8 HxWx3, depth uint16 HxW in mm) seen from `pose` (CameraPose).

        `camera_faces` are Faces fixed in the optical frame, e.g. an object hanging in front of the lens (the
        false positive of the thesis' field experiment).
        """
        r_cw = pose.rotation.T
        t_cw = -r_cw @ pose.position
        rgb, depth_m = self._ground(pose, r_cw, t_cw)
        for pts_cam, color in self._visible_faces(pose, r_cw, t_cw):
            self._draw_face(rgb, depth_m, pts_cam, color)
        for face in camera_faces:
            self._draw_face(rgb, depth_m, face.vertices.T, face.color)
        k = int(self.rng.integers(NOISE_BANK_SIZE))
        valid = cv2.inRange(depth_m, self.sensor.min_depth, self.sensor.max_depth)
        if noise:
            if self.image_noise:
                plus, minus = self.image_noise[k]
                cv2.add(rgb, plus, dst=rgb)
                cv2.subtract(rgb, minus, dst=rgb)
            # depth noise sigma0 + k d^2, computed in place: depth_m += (s0 + k d^2) * n
            noisy = np.multiply(depth_m, depth_m, out=self._scratch)
            noisy *= np.float32(self.depth_sigma_k)
            noisy += np.float32(self.depth_sigma0)
            noisy *= self.depth_noise[k]
            depth_m += noisy
            cv2.bitwise_and(valid, self.present[k], dst=valid)
        np.multiply(depth_m, np.float32(1000.0), out=depth_m)
        np.minimum(depth_m, np.float32(65535.0), out=depth_m)
        depth_mm = np.zeros((self.height, self.width), np.uint16)
        cv2.bitwise_or(depth_m.astype(np.uint16), depth_mm, dst=depth_mm, mask=valid)
        return rgb, depth_mm

    def _visible_faces(self, pose, r_cw, t_cw):
        """Faces in front of the camera, facing it and overlapping the image: (3 x k camera points, colour)."""
        if not self.faces:
            return []
        cam = self.all_vertices @ r_cw.T + t_cw
        facing = np.einsum("ij,ij->i", self.face_normals, pose.position - self.face_origins) > 0.0
        z = cam[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = self.k[0, 0] * cam[:, 0] / z + self.k[0, 2]
            v = self.k[1, 1] * cam[:, 1] / z + self.k[1, 2]
        starts = self.face_starts
        in_front = np.minimum.reduceat(z, starts) >= NEAR_PLANE
        on_image = (
            (np.maximum.reduceat(u, starts) >= 0)
            & (np.minimum.reduceat(u, starts) < self.width)
            & (np.maximum.reduceat(v, starts) >= 0)
            & (np.minimum.reduceat(v, starts) < self.height)
        )
        chosen = np.nonzero(facing & in_front & on_image)[0]
        ends = np.append(starts[1:], len(z))
        return [(cam[starts[i] : ends[i]].T, self.faces[i].color) for i in chosen]

    def _ground(self, pose, r_cw, t_cw):
        """Grass texture warped onto the image, and the ground's depth along z (inf where unseen)."""
        res = TEXTURE_RESOLUTION
        # texel (i, j) -> world (i*res, j*res, 0) -> camera -> pixel: H = K [r1 r2 t] A
        m = np.column_stack([r_cw[:, 0] * res, r_cw[:, 1] * res, t_cw])
        h_tex_img, inside = footprint_shift(
            _inverse3(self.k @ m), self.corners, self.texture_period, self.texture.shape[1]
        )
        rgb = cv2.warpPerspective(
            self.texture,
            h_tex_img,
            (self.width, self.height),
            flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
            borderMode=cv2.BORDER_REPLICATE if inside else cv2.BORDER_WRAP,
        )
        # ray of pixel in optical frame (xn, yn, 1) at depth z reaches world z = pz + z * (R_wc row 2 . ray)
        row = pose.rotation[2].astype(np.float32)
        down = row[0] * self.xn + row[1] * self.yn + row[2]  # world dz per metre of optical depth
        with np.errstate(divide="ignore", invalid="ignore"):
            depth = np.float32(-pose.position[2]) / down
        if row[2] > -0.75:  # tilted far enough that part of the image may look above the horizon
            sky = ~(depth > 0)
            if sky.any():
                depth[sky] = np.inf
                rgb[sky] = (150, 190, 235)
        return rgb, depth

    def _draw_face(self, rgb, depth, pts_cam, color):
        """Fill one face into the colour and depth images where it is nearer than what is there."""
        if np.any(pts_cam[2] < NEAR_PLANE):
            return
        uv = (self.k @ pts_cam)[:2] / pts_cam[2]
        u0, v0 = np.floor(uv.min(axis=1)).astype(int)
        u1, v1 = np.ceil(uv.max(axis=1)).astype(int)
        u0, v0 = max(u0, 0), max(v0, 0)
        u1, v1 = min(u1, self.width - 1), min(v1, self.height - 1)
        if u0 > u1 or v0 > v1:
            return
        # inverse depth on the face's plane n.X = e is affine in (xn, yn): 1/z = n.(xn, yn, 1) / e
        p0, p1, p2 = pts_cam[:, 0], pts_cam[:, 1], pts_cam[:, 2]
        a, b = p1 - p0, p2 - p0
        normal = np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
        e = float(normal @ p0)
        if abs(e) < 1e-12:
            return
        shift = 4
        poly = np.round((uv.T - [u0, v0]) * (1 << shift)).astype(np.int32)
        mask = np.zeros((v1 - v0 + 1, u1 - u0 + 1), np.uint8)
        cv2.fillPoly(mask, [poly], 1, lineType=cv2.LINE_8, shift=shift)
        inv_z = (normal[0] * self.xn[:, u0 : u1 + 1] + normal[1] * self.yn[v0 : v1 + 1] + normal[2]) / e
        face_depth = 1.0 / np.maximum(inv_z, 1e-6)
        roi_depth = depth[v0 : v1 + 1, u0 : u1 + 1]
        sel = (mask > 0) & (face_depth < roi_depth)
        roi_depth[sel] = face_depth[sel]
        rgb[v0 : v1 + 1, u0 : u1 + 1][sel] = np.clip(np.round(color), 0, 255).astype(np.uint8)
