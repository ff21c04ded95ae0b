#!/usr/bin/python3
"""Screenshot of `simulation.launch rviz:=true` under Xvfb, and what it must show (issue 16; `make test`'s
"rviz screenshot" stage).

Starts Xvfb (a free display), the simulation with RViz and rviz/simulation.rviz (or `--rviz-config`), lets the
mission (`mission --attach`) take the drones off and search, and waits until a drone's SensFuse has a valid
estimate, some simulated seconds more have passed and a drone's camera sees objects now (so detections and
ellipsoids are drawn). Then it takes screenshots with ImageMagick's `import`, a few seconds apart, until one shows
everything. `check()` lists what is missing:
- each drone's colour (its body and camera footprint, the stub simulator's markers) in the 3-D view;
- the detections' ellipsoids, and a covariance ellipsoid of an estimate or goal;
- a display in Error state: RViz draws its name in the Displays panel in its error colour;
- RViz errors: ERROR/FATAL lines of /rviz in the run's rosout.log up to the screenshot, or RViz dying.

    source .catkin_ws/devel/setup.bash; /usr/bin/python3 tools/rviz_screenshot.py --out /tmp/rviz.png

exits 1, naming what is missing, when a check fails. Without `--out` it regenerates
docs/figures/rviz_simulation.png.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import cv2
import numpy as np

from perception_formation.nodelets.markers import DETECTION_RGBA, DRONE_PALETTE, ESTIMATE_RGBA, GOAL_RGBA
from perception_formation.tools.launcher import (
    RECORDER_STOP_TIMEOUT,
    SystemLauncher,
    own_group_ending_with_parent,
    stop_process_group,
)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

UAVS = ["uav1", "uav2", "uav3"]
#: RViz's background colour (rviz/simulation.rviz Global Options): the 3-D view is where it is
BACKGROUND = (48, 48, 48)
#: [s] of sim time since the last detection: a drone's camera sees objects now
RECENT_DETECTION = 0.5
#: screenshots taken, 2 s apart, until one shows every marker (RViz renders at a few fps in software)
ATTEMPTS = 5
#: pixels of a colour class that count as "drawn"
MIN_PIXELS = {"drone": 150, "detection": 15, "ellipsoid": 15}
#: RViz's text colour of a display in Error state (rviz StatusProperty::status_colors_); Warn is (192, 128, 0)
ERROR_TEXT = (192, 32, 32)
#: the Displays tree's expander arrows and display icons (a marker display's icon has a red ball): not text
DISPLAY_ICON_COLUMNS = 40
#: red text pixels in the Displays panel that count as a display in Error state
MAX_ERROR_TEXT_PIXELS = 10
#: rosout.log lines of RViz at ERROR or FATAL level
RVIZ_ERROR_LINE = re.compile(r"^\S+ (ERROR|FATAL) /rviz ")
RVIZ_DIED = re.compile(r"\[rviz-\d+\] process has died")


def start_xvfb(size=(1400, 900)):
    """Xvfb on a display it picks itself (-displayfd): (process, ':N')."""
    read, write = os.pipe()
    process = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", "%dx%dx24" % size, "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=own_group_ending_with_parent,
    )
    os.close(write)
    number = b""
    while not number.endswith(b"\n"):
        chunk = os.read(read, 16)
        if not chunk:
            raise RuntimeError("Xvfb exited before it named its display")
        number += chunk
    os.close(read)
    return process, ":" + number.decode().strip()


def wait_until_detecting(uavs, sim_seconds, timeout, mission):
    """Wait until one drone's SensFuse estimate is valid, `sim_seconds` more simulated seconds have passed and a
    drone's camera sees objects now (its detections' ellipsoids are SensFuse's markers of the last frame). The
    mission, `mission --attach`, flies the drones meanwhile."""
    import rospy

    from perception_formation.msg import CentroidEstimate, DetectionArray

    rospy.init_node("rviz_screenshot", anonymous=True, disable_signals=True)
    valid, detecting = [], [-1.0]

    def on_detections(msg):
        if msg.detections:
            detecting[0] = rospy.get_time()

    subs = [
        rospy.Subscriber(
            "/%s/sens_fuse/estimate" % uav, CentroidEstimate, lambda m: m.valid and valid.append(rospy.get_time())
        )
        for uav in uavs
    ]
    subs += [rospy.Subscriber("/%s/blob_det/detections" % uav, DetectionArray, on_detections) for uav in uavs]

    def ready():
        now = rospy.get_time()
        return valid and now >= valid[0] + sim_seconds and now - detecting[0] < RECENT_DETECTION

    deadline = time.time() + timeout
    while time.time() < deadline and not ready():
        if mission.poll() is not None:
            raise RuntimeError("the mission ended (exit %s) before the screenshot" % mission.returncode)
        time.sleep(0.1)
    for sub in subs:
        sub.unregister()
    if not valid:
        raise RuntimeError("no drone's SensFuse had a valid estimate within %.0f s" % timeout)
    if not ready():
        raise RuntimeError("no drone saw objects at the end of the %.0f s" % timeout)


def screenshot(display, path):
    subprocess.run(["import", "-display", display, "-window", "root", path], check=True)


def load_rgb(path):
    return cv2.cvtColor(cv2.imread(path), cv2.COLOR_BGR2RGB)


def _near(image, rgb, tolerance):
    return np.all(np.abs(image.astype(int) - np.asarray(rgb)) <= tolerance, axis=-1)


def view_region(image):
    """The 3-D view: the rows and columns mostly of RViz's background colour (slices), or None."""
    background = _near(image, BACKGROUND, 2)
    rows = np.nonzero(background.mean(axis=1) > 0.3)[0]  # the panels' swatches and icons are far fewer
    cols = np.nonzero(background.mean(axis=0) > 0.3)[0]
    if rows.size < 100 or cols.size < 100:
        return None
    return slice(rows.min(), rows.max() + 1), slice(cols.min(), cols.max() + 1)


def _hue(rgb):
    """OpenCV's hue (0-180) of an RGB colour in [0, 255]."""
    return int(cv2.cvtColor(np.uint8([[[int(round(c)) for c in rgb]]]), cv2.COLOR_RGB2HSV)[0, 0, 0])


def _blend(rgba, under):
    return [255 * c * rgba[3] + u * (1 - rgba[3]) for c, u in zip(rgba[:3], under)]


def hue_mask(view, hues, min_saturation, margin=8):
    """Pixels whose hue lies within `margin` of the range of `hues`, saturated and not dark: a marker's colour
    however it is lit."""
    hsv = cv2.cvtColor(np.ascontiguousarray(view, dtype=np.uint8), cv2.COLOR_RGB2HSV).astype(int)
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    return (h >= min(hues) - margin) & (h <= max(hues) + margin) & (s > min_saturation) & (v > 70)


def ellipsoid_mask(view):
    """An estimate's (yellow) or goal's (green) ellipsoid: hues between the two, however blended with each other
    or the background. No other marker of the 3-D view has them (drones: the palette's blue, orange and purple;
    objects: red, blue, cyan, teal, pink)."""
    return hue_mask(view, [_hue(_blend(rgba, BACKGROUND)) for rgba in (ESTIMATE_RGBA, GOAL_RGBA)], 120)


def detection_mask(view):
    """A detection's magenta ellipsoid over the background or over a red or blue object. The pink object's hue
    (173) is beyond the range (138-160), and uav3's purple is far less saturated."""
    unders = [BACKGROUND, (255, 0, 0), (200, 0, 0), (0, 0, 255), (0, 0, 200)]
    return hue_mask(view, [_hue(_blend(DETECTION_RGBA, under)) for under in unders], 160)


def colour_counts(image):
    """{class: pixels} in the 3-D view. drone <i>: its palette colour (unlit footprint lines, lit body);
    detection: detection_mask; ellipsoid: ellipsoid_mask."""
    region = view_region(image)
    if region is None:
        return {}
    view = image[region]
    counts = {}
    for index, uav in enumerate(UAVS):
        colour = [255 * c for c in DRONE_PALETTE[index]]
        counts["drone " + uav] = int(np.count_nonzero(_near(view, colour, 18)))
    counts["detection"] = int(np.count_nonzero(detection_mask(view)))
    counts["ellipsoid"] = int(np.count_nonzero(ellipsoid_mask(view)))
    return counts


def display_error_pixels(image):
    """Pixels of RViz's error text colour in the Displays panel: the white rows left of the 3-D view, right of the
    icons (the camera image panel above may show red objects, its rows are not white)."""
    region = view_region(image)
    left = image[:, DISPLAY_ICON_COLUMNS : region[1].start] if region is not None else image[:, DISPLAY_ICON_COLUMNS:]
    if left.shape[1] == 0:
        return 0
    white_rows = np.all(left >= 235, axis=-1).mean(axis=1) > 0.6
    panel = left[white_rows].astype(int)
    r, g, b = panel[..., 0], panel[..., 1], panel[..., 2]
    red = (r > 150) & (g < 120) & (b < 120) & (r - np.maximum(g, b) > 60)
    return int(np.count_nonzero(red))


def rviz_errors(rosout_text, launch_text):
    """RViz's ERROR/FATAL lines in rosout.log, and its death in the launch log."""
    lines = [line for line in rosout_text.splitlines() if RVIZ_ERROR_LINE.match(line)]
    return lines + [line for line in launch_text.splitlines() if RVIZ_DIED.search(line)]


def check(image, rosout_text="", launch_text=""):
    """What the screenshot lacks (empty when everything is drawn and RViz reported no error)."""
    counts = colour_counts(image)
    if not counts:
        return ["no RViz 3-D view (its background colour) in the screenshot"]
    problems = []
    for name, pixels in sorted(counts.items()):
        need = MIN_PIXELS[name.split()[0]]
        if pixels < need:
            problems.append("%s: %d pixels of its colour, fewer than %d" % (name, pixels, need))
    error_pixels = display_error_pixels(image)
    if error_pixels > MAX_ERROR_TEXT_PIXELS:
        problems.append(
            "a display in Error state: %d pixels of RViz's error colour in the Displays panel" % error_pixels
        )
    problems += ["RViz error: " + line for line in rviz_errors(rosout_text, launch_text)]
    return problems


def _read(path):
    try:
        with open(path, errors="replace") as handle:
            return handle.read()
    except OSError:
        return ""


def take(out, rviz_config=None, sim_seconds=4.0, timeout=600.0, keep=None):
    """Run the simulation with RViz under Xvfb and screenshot it into `out`. Returns (rosout.log text up to the
    screenshot, the launch log's text)."""
    work = keep or tempfile.mkdtemp(prefix="rviz_screenshot_")
    os.makedirs(work, exist_ok=True)
    xvfb, display = start_xvfb()
    os.environ["DISPLAY"] = display
    os.environ.setdefault("LIBGL_ALWAYS_SOFTWARE", "1")
    launch_args = {"rviz": "true"}
    if rviz_config:
        launch_args["rviz_config"] = os.path.abspath(rviz_config)
    launcher = SystemLauncher(work, "perception_formation", "simulation.launch", launch_args, {})
    rosout_text = ""
    try:
        launcher.start()
        launcher.wait_for_sim_time(60.0)
        mission_log = open(os.path.join(work, "mission.log"), "w")
        mission = subprocess.Popen(
            ["rosrun", "perception_formation", "mission", "--attach", "--out", os.path.join(work, "mission")],
            stdout=mission_log,
            stderr=subprocess.STDOUT,
            preexec_fn=own_group_ending_with_parent,
        )
        try:
            wait_until_detecting(UAVS, sim_seconds, timeout, mission)
            for _ in range(ATTEMPTS):
                time.sleep(2.0)
                screenshot(display, out)
                if not check(load_rgb(out)):
                    break
            rosout_text = _read(os.path.join(work, "ros_log", "latest", "rosout.log"))
        finally:
            stop_process_group(mission, timeout=RECORDER_STOP_TIMEOUT + 15.0)  # it stops its recorder first
            mission_log.close()
    finally:
        launcher.stop()
        stop_process_group(xvfb, timeout=10)
    launch_text = _read(os.path.join(work, "launch.log"))
    if keep is None:
        shutil.rmtree(work, ignore_errors=True)
    return rosout_text, launch_text


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=os.path.join(REPO, "docs", "figures", "rviz_simulation.png"))
    parser.add_argument("--rviz-config", help="RViz config to show (default: rviz/simulation.rviz)")
    parser.add_argument("--sim-seconds", type=float, default=4.0, help="after the first valid estimate")
    parser.add_argument("--timeout", type=float, default=600.0, help="[s] of wall time for the drones to detect")
    parser.add_argument("--keep", help="directory for the launch log and the ROS logs (default: removed)")
    args = parser.parse_args()
    start = time.time()
    rosout_text, launch_text = take(args.out, args.rviz_config, args.sim_seconds, args.timeout, args.keep)
    image = load_rgb(args.out)
    print("colour pixels in the 3-D view: %s" % colour_counts(image))
    print("error-coloured pixels in the Displays panel: %d" % display_error_pixels(image))
    problems = check(image, rosout_text, launch_text)
    for problem in problems:
        print("MISSING: " + problem)
    print("screenshot: %s (%s, %.0f s)" % (args.out, "FAILED" if problems else "ok", time.time() - start))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
