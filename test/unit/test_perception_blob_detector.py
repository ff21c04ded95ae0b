"""BlobDetector on synthetic plates drawn on grass-like texture."""

import cv2
import numpy as np
import pytest

from perception_formation.perception.blob_detector import BlobDetector
from perception_formation.perception.color_sets import DEFAULT_COLORS, parse_colors, select_color_set
from perception_formation.perception.synthetic_images import PLATE_BGR, draw_square, grass

H, W = 480, 640
ALL_COLORS = list(parse_colors(DEFAULT_COLORS).values())


@pytest.fixture(scope="module")
def field():
    return grass(H, W, seed=3)


def found(blobs):
    return sorted((b.label, b.u, b.v) for b in blobs)


def test_grass_alone_gives_no_detection():
    detector = BlobDetector(ALL_COLORS)
    for seed in range(4):
        assert detector.detect(grass(H, W, seed=seed), "bgr8") == []


@pytest.mark.parametrize("name", sorted(PLATE_BGR))
def test_each_colour_found_with_its_label_and_centre(field, name):
    img = draw_square(field.copy(), (413, 157), 18, PLATE_BGR[name])
    blobs = BlobDetector(ALL_COLORS).detect(img, "bgr8")
    assert [b.label for b in blobs] == [name]
    assert abs(blobs[0].u - 413) <= 1.0 and abs(blobs[0].v - 157) <= 1.0
    assert blobs[0].area == pytest.approx(37 * 37, rel=0.15)


def test_ground_set_finds_only_its_colours(field):
    img = field.copy()
    centres = {"red": (100, 100), "blue": (300, 120), "purple": (500, 100), "orange": (100, 350), "green": (300, 350)}
    for name, c in centres.items():
        draw_square(img, c, 15, PLATE_BGR[name])
    blobs = BlobDetector(select_color_set("ground")).detect(img, "bgr8")
    assert [b.label for b in blobs] == ["red", "blue", "purple"]
    for b in blobs:
        u, v = centres[b.label]
        assert abs(b.u - u) <= 1.0 and abs(b.v - v) <= 1.0


def test_rgb8_and_bgr8_are_both_read_correctly(field):
    bgr = draw_square(field.copy(), (200, 200), 20, PLATE_BGR["red"])
    draw_square(bgr, (400, 200), 20, PLATE_BGR["blue"])
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    detector = BlobDetector(select_color_set("ground"))
    assert found(detector.detect(bgr, "bgr8")) == found(detector.detect(rgb, "rgb8"))
    assert [(b.label, round(b.u)) for b in detector.detect(rgb, "rgb8")] == [("red", 200), ("blue", 400)]
    # the original's defect: reading an rgb8 image as bgr8 swaps red and blue
    assert [(b.label, round(b.u)) for b in detector.detect(rgb, "bgr8")] == [("red", 400), ("blue", 200)]


def test_other_encodings_are_refused(field):
    detector = BlobDetector(ALL_COLORS)
    with pytest.raises(ValueError, match="encoding"):
        detector.detect(field, "mono8")
    with pytest.raises(ValueError, match="H x W x 3"):
        detector.detect(np.zeros((0, 0, 3), np.uint8), "bgr8")


def test_plate_with_hole_tree_gives_plate_and_hole_at_the_same_centre(field):
    """KEEP of the original's RETR_TREE: a hole larger than the area threshold is a second blob of the plate's
    colour, centred on the hole (here the plate's centre); RETR_EXTERNAL gives the plate alone."""
    img = draw_square(field.copy(), (320, 240), 30, PLATE_BGR["red"], hole_half_size=10, background=field)
    tree = BlobDetector(ALL_COLORS).detect(img, "bgr8")
    assert [b.label for b in tree] == ["red", "red"]
    outer, hole = sorted(tree, key=lambda b: -b.area)
    assert outer.area == pytest.approx(61 * 61, rel=0.1)
    assert hole.area == pytest.approx(21 * 21, rel=0.25)
    for b in tree:
        assert abs(b.u - 320) <= 1.0 and abs(b.v - 240) <= 1.0
    external = BlobDetector(ALL_COLORS, retrieval="external").detect(img, "bgr8")
    assert len(external) == 1 and abs(external[0].area - outer.area) < 1e-9


def test_small_hole_below_threshold_adds_nothing(field):
    img = draw_square(field.copy(), (320, 240), 30, PLATE_BGR["blue"], hole_half_size=5, background=field)
    blobs = BlobDetector(ALL_COLORS).detect(img, "bgr8")
    assert len(blobs) == 1 and abs(blobs[0].u - 320) <= 1.0 and abs(blobs[0].v - 240) <= 1.0


def test_touching_plates_of_different_colours_are_separate(field):
    img = draw_square(field.copy(), (300, 240), 20, PLATE_BGR["red"])
    draw_square(img, (341, 240), 20, PLATE_BGR["blue"])  # columns 280-320 and 321-361: edges touch
    blobs = BlobDetector(select_color_set("ground")).detect(img, "bgr8")
    assert [b.label for b in blobs] == ["red", "blue"]
    assert abs(blobs[0].u - 300) <= 1.0 and abs(blobs[1].u - 341) <= 1.0
    assert all(abs(b.v - 240) <= 1.0 for b in blobs)


def test_touching_plates_of_the_same_colour_merge_into_one_blob(field):
    """A limitation the original shares: one mask, one connected component, one detection at the union's centre."""
    img = draw_square(field.copy(), (300, 240), 20, PLATE_BGR["red"])
    draw_square(img, (341, 240), 20, PLATE_BGR["red"])
    blobs = BlobDetector(ALL_COLORS).detect(img, "bgr8")
    assert len(blobs) == 1
    assert abs(blobs[0].u - 320.5) <= 1.0 and abs(blobs[0].v - 240) <= 1.0


def test_plate_cut_by_the_border_is_centred_on_its_visible_part(field):
    img = draw_square(field.copy(), (5, 200), 20, PLATE_BGR["purple"])  # visible columns 0-25
    blobs = BlobDetector(ALL_COLORS).detect(img, "bgr8")
    assert [b.label for b in blobs] == ["purple"]
    assert abs(blobs[0].u - 12.5) <= 1.0 and abs(blobs[0].v - 200) <= 1.0


def test_area_threshold_is_strict_and_configurable(field):
    img = draw_square(field.copy(), (320, 240), 6, PLATE_BGR["blue"])  # 13 x 13 = 169 px^2
    assert BlobDetector(ALL_COLORS).detect(img, "bgr8") == []
    assert len(BlobDetector(ALL_COLORS, min_area=100).detect(img, "bgr8")) == 1


def test_morphology_cuts_a_thin_attachment_off_a_plate(field):
    """Optional clean-up (off by default, as the original): an open + close removes a thin red line touching the
    plate, which otherwise drags the enclosing circle's centre along it."""
    img = draw_square(field.copy(), (320, 240), 20, PLATE_BGR["red"])
    cv2.line(img, (340, 240), (420, 240), PLATE_BGR["red"], 3)
    plain = BlobDetector(ALL_COLORS).detect(img, "bgr8")
    cleaned = BlobDetector(ALL_COLORS, morphology=7).detect(img, "bgr8")
    assert len(plain) == 1 and plain[0].u > 330
    assert len(cleaned) == 1 and abs(cleaned[0].u - 320) <= 1.0 and abs(cleaned[0].v - 240) <= 1.0


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="retrieval"):
        BlobDetector(ALL_COLORS, retrieval="list")
    with pytest.raises(ValueError, match="morphology"):
        BlobDetector(ALL_COLORS, morphology=-1)
    with pytest.raises(ValueError, match="blur_kernel"):
        BlobDetector(ALL_COLORS, blur_kernel=4)
    with pytest.raises(ValueError, match="colour"):
        BlobDetector([])


def test_debug_drawing_marks_blobs(field):
    img = draw_square(field.copy(), (320, 240), 20, PLATE_BGR["blue"])
    detector = BlobDetector(ALL_COLORS)
    blobs = detector.detect(img, "bgr8")
    drawn = detector.draw(img.copy(), blobs)
    assert tuple(drawn[240, 320]) == (255, 100, 0)
