"""BlobDetector processes only the candidate box of an image: the blobs are exactly those of the whole image.

Plates of every colour, of any size, anywhere (across the image border too), on the renderer's grass and on
random bright clutter; blur on and off, morphology on and off, both retrieval modes, both encodings, and a colour
whose V range starts at 0 (no box at all).
"""

import cv2
import numpy as np
import pytest

from perception_formation.perception.blob_detector import BlobDetector
from perception_formation.perception.color_sets import DEFAULT_COLORS, parse_color, parse_colors
from perception_formation.perception.synthetic_images import PLATE_BGR, grass
from perception_formation.sim.renderer import make_grass_texture

H, W = 120, 160
ALL_COLORS = list(parse_colors(DEFAULT_COLORS).values())


def _render_grass(seed):
    """A patch of the simulator's grass (dark: V <= 140), as BGR."""
    texture = make_grass_texture(seed % 4)
    y, x = (seed * 37) % (texture.shape[0] - H), (seed * 53) % (texture.shape[1] - W)
    return np.ascontiguousarray(texture[y : y + H, x : x + W, ::-1])


def _scene(rng):
    seed = int(rng.integers(1000))
    # mostly the simulator's grass; sometimes the synthetic grass, whose bright specks keep the whole image
    image = _render_grass(seed) if rng.random() < 0.7 else grass(H, W, seed=seed)
    for _ in range(int(rng.integers(0, 4))):
        color = PLATE_BGR[sorted(PLATE_BGR)[int(rng.integers(len(PLATE_BGR)))]]
        centre = rng.uniform([-20, -20], [W + 20, H + 20])
        size = rng.uniform(3, 60)
        angle = rng.uniform(0, 180)
        box = cv2.boxPoints((tuple(centre), (size, size * rng.uniform(0.3, 1.5)), angle)).astype(np.int32)
        cv2.fillPoly(image, [box], tuple(int(c) for c in color))
    if rng.random() < 0.3:  # bright clutter: isolated pixels and specks near the V bounds
        ys, xs = rng.integers(0, H, 30), rng.integers(0, W, 30)
        image[ys, xs] = rng.integers(150, 256, (30, 3))
    return image


def _same(a, b):
    assert [(x.label, x.u, x.v, x.radius, x.area, x.bbox) for x in a] == [
        (x.label, x.u, x.v, x.radius, x.area, x.bbox) for x in b
    ]
    assert all(np.array_equal(x.contour, y.contour) for x, y in zip(a, b))


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"blur_kernel": 0},
        {"morphology": 5},
        {"retrieval": "external", "min_area": 10.0},
        {"blur_kernel": 7, "morphology": 3, "min_area": 0.0},
    ],
)
@pytest.mark.parametrize("encoding", ["bgr8", "rgb8"])
def test_the_candidate_box_gives_the_blobs_of_the_whole_image(options, encoding):
    detector = BlobDetector(ALL_COLORS, **options)
    rng = np.random.default_rng(len(options) * 7 + len(encoding))
    boxed = 0
    for _ in range(60):
        image = _scene(rng)
        box = detector.candidate_box(image)
        boxed += box is None or box != (0, 0, W, H)
        _same(detector.detect(image, encoding), detector.detect(image, encoding, whole=True))
    assert boxed > 10  # most scenes left part of the image out


def test_bare_grass_has_no_candidate_box():
    assert BlobDetector(ALL_COLORS).candidate_box(_render_grass(2)) is None


def test_a_colour_that_starts_at_black_keeps_the_whole_image():
    dark = parse_color("dark", {"bands": [{"h": [0, 180], "s": [0, 255], "v": [0, 60]}]})
    detector = BlobDetector([dark] + ALL_COLORS)
    image = grass(H, W, seed=1)
    assert detector.candidate_box(image) == (0, 0, W, H)
    _same(detector.detect(image, "bgr8"), detector.detect(image, "bgr8", whole=True))
