"""The RViz screenshot checker (tools/rviz_screenshot.py) on the committed screenshot and on doctored copies of it:
each check must pass on what RViz drew and fail when its part is gone."""

import os
import sys

import cv2
import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "tools"))

import rviz_screenshot as shot  # noqa: E402

FIGURE = os.path.join(REPO, "docs", "figures", "rviz_simulation.png")


@pytest.fixture
def image():
    return cv2.cvtColor(cv2.imread(FIGURE), cv2.COLOR_BGR2RGB)


def _paint_out(image, mask):
    out = image.copy()
    out[mask] = shot.BACKGROUND
    return out


def test_the_committed_screenshot_passes(image):
    assert shot.check(image) == []


def test_a_drone_whose_markers_are_gone_is_named(image):
    colour = [255 * c for c in shot.DRONE_PALETTE[1]]
    problems = shot.check(_paint_out(image, shot._near(image, colour, 18)))
    assert [p for p in problems if p.startswith("drone uav2:")], problems
    assert not [p for p in problems if p.startswith(("drone uav1:", "drone uav3:"))], problems


def test_missing_ellipsoids_fail(image):
    r, g, b = (image[..., i].astype(int) for i in range(3))
    yellowish = (r > 60) & (g > 60) & (b < 0.8 * np.minimum(r, g))
    greenish = (g > r + 10) & (g > b + 10)
    problems = shot.check(_paint_out(image, yellowish | greenish))
    assert [p for p in problems if p.startswith("ellipsoid:")], problems


def test_missing_detections_fail(image):
    assert shot.colour_counts(image)["detection"] >= shot.MIN_PIXELS["detection"]
    problems = shot.check(_paint_out(image, shot.detection_mask(image)))
    assert [p for p in problems if p.startswith("detection:")], problems


@pytest.mark.parametrize("light", [1.0, 0.7, 0.45])
def test_objects_and_drones_are_not_detections_or_ellipsoids(light):
    colours = [(255, 77, 112), (255, 0, 0), (0, 0, 255), (0, 255, 255), (15, 222, 176)]  # the world's objects
    colours += [[255 * c for c in rgb] for rgb in shot.DRONE_PALETTE[:3]]
    patch = np.array([[[light * c for c in rgb] for rgb in colours]], np.uint8)
    assert not shot.detection_mask(patch).any() and not shot.ellipsoid_mask(patch).any()


def _written_in_the_displays_panel(image, text, rgb):
    """A copy of `image` with `text` in `rgb` on a row of the Displays tree, where RViz names its displays."""
    region = shot.view_region(image)
    left = image[:, shot.DISPLAY_ICON_COLUMNS : region[1].start]
    white_rows = np.nonzero(np.all(left >= 235, axis=-1).mean(axis=1) > 0.6)[0]
    row = int(white_rows[len(white_rows) // 2])
    doctored = image.copy()
    origin = (shot.DISPLAY_ICON_COLUMNS + 10, row + 4)
    cv2.putText(doctored, text, origin, cv2.FONT_HERSHEY_SIMPLEX, 0.35, rgb, 1, cv2.LINE_AA)
    return doctored


def test_a_display_in_error_state_fails(image):
    assert shot.display_error_pixels(image) == 0
    problems = shot.check(_written_in_the_displays_panel(image, "Error", shot.ERROR_TEXT))
    assert [p for p in problems if "Error state" in p], problems


def test_a_warning_coloured_display_is_not_an_error(image):
    assert shot.display_error_pixels(_written_in_the_displays_panel(image, "Warn", (192, 128, 0))) == 0


def test_rviz_errors_come_from_its_rosout_lines_and_its_death():
    rosout = "\n".join(
        [
            "0.000000000 INFO /rviz [render_system.cpp:475(makeRenderWindow)] [topics: /rosout] Stereo NOT SUPPORTED",
            "12.3 ERROR /uav1/pf_manager [sens_fuse.py:10(f)] [topics: /rosout] not RViz's",
            "12.5 ERROR /rviz [display.cpp:1(f)] [topics: /rosout] Could not load plugin",
        ]
    )
    launch = "process[rviz-10]: started with pid [5642]\n[rviz-10] process has died [pid 5642, exit code -11]"
    errors = shot.rviz_errors(rosout, launch)
    assert len(errors) == 2 and "Could not load plugin" in errors[0] and "process has died" in errors[1]
    assert shot.rviz_errors(rosout.splitlines()[0], launch.splitlines()[0]) == []


def test_no_rviz_view_at_all():
    assert shot.check(np.full((900, 1400, 3), 200, np.uint8)) == [
        "no RViz 3-D view (its background colour) in the screenshot"
    ]
