#!/usr/bin/python3
"""BlobDet per-frame cost at 640x480 with three colours, against the bare OpenCV operations it cannot avoid.

node: BlobDet's whole per-frame path without ROS transport (sensor_msgs/Image -> numpy, blob detection, blob
depths, projection, covariances, DetectionArray build) = perception_formation.nodelets.blob_det.process_frame.
floor: GaussianBlur 5x5, cvtColor to HSV, inRange once per HSV band (4: red has two), findContours per colour
and minEnclosingCircle per contour, on the same frame. Both run interleaved in the same process, single-threaded
OpenCV (one core); both figures are the medians of the least disturbed of several blocks of frames.
Needs the built messages (source devel/setup.bash).
"""

import time

import cv2
import numpy as np
import rospy
from geometry_msgs.msg import Transform
from sensor_msgs.msg import Image
from std_msgs.msg import Header

from perception_formation.nodelets.blob_det import process_frame
from perception_formation.perception.blob_detector import BlobDetector
from perception_formation.perception.blob_locator import BlobLocator
from perception_formation.perception.color_sets import select_color_set
from perception_formation.perception.projection import CameraIntrinsics, RGBDCamera
from perception_formation.perception.synthetic_images import PLATE_BGR, draw_square, grass

W, H = 640, 480
BLOCKS, FRAMES_PER_BLOCK = 6, 50
DRONES, RATE_HZ = 3, 30.0
PLATES = [
    ("red", (120, 100)),
    ("blue", (320, 140)),
    ("purple", (520, 110)),
    ("red", (200, 330)),
    ("blue", (420, 360)),
    ("purple", (560, 400)),
]


def scene():
    """rgb8 and 16UC1 messages of grass with two plates of each colour of the `ground` set, 5 m below."""
    bgr = grass(H, W, seed=7)
    depth = np.full((H, W), 5000, np.uint16)
    for name, (u, v) in PLATES:
        draw_square(bgr, (u, v), 18, PLATE_BGR[name])
        depth[v - 18 : v + 19, u - 18 : u + 19] = 4850
    header = Header(stamp=rospy.Time(100, 0), frame_id="uav1/rgbd_down/color_optical")
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    rgb_msg = Image(header=header, height=H, width=W, encoding="rgb8", step=W * 3, data=rgb.tobytes())
    depth_msg = Image(header=header, height=H, width=W, encoding="16UC1", step=W * 2, data=depth.tobytes())
    return rgb_msg, depth_msg


def floor_ops(rgb, bands):
    """The OpenCV operations of one frame alone."""
    hsv = cv2.cvtColor(cv2.GaussianBlur(rgb, (5, 5), 0), cv2.COLOR_RGB2HSV)
    count = 0
    for color_bands in bands:
        masks = [cv2.inRange(hsv, lo, hi) for lo, hi in color_bands]
        for contour in cv2.findContours(masks[0], cv2.RETR_TREE, cv2.CHAIN_APPROX_SIMPLE)[-2]:
            cv2.minEnclosingCircle(contour)
            count += 1
    return count


def run():
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        return _measure()
    finally:
        cv2.setNumThreads(threads)


def _measure():
    colors = select_color_set("ground")
    locator = BlobLocator(BlobDetector(colors))
    camera = RGBDCamera(CameraIntrinsics([615.0, 0, 319.5, 0, 615.0, 239.5, 0, 0, 1], [0.0] * 5, W, H))
    transform = Transform()
    transform.translation.x, transform.translation.y, transform.translation.z = 5.0, 4.0, 5.0
    s = np.sqrt(0.5)
    transform.rotation.x, transform.rotation.y, transform.rotation.z, transform.rotation.w = s, -s, 0.0, 0.0
    rgb_msg, depth_msg = scene()
    rgb = np.frombuffer(rgb_msg.data, np.uint8).reshape(H, W, 3)
    bands = [[(np.array(b.lower, np.uint8), np.array(b.upper, np.uint8)) for b in c.bands] for c in colors]

    msg = process_frame(
        locator, camera, rgb_msg, depth_msg, transform, "uav1/gps_origin", "uav1", rgb_msg.header.frame_id
    )[0]
    if sorted(d.color for d in msg.detections) != sorted(name for name, _ in PLATES):
        raise RuntimeError("benchmark scene not detected as drawn: %r" % [d.color for d in msg.detections])

    blocks = []  # (node median, floor median) of each block of interleaved frames
    for _ in range(BLOCKS):
        node_times, floor_times = [], []
        for _ in range(FRAMES_PER_BLOCK):
            t0 = time.perf_counter()
            process_frame(
                locator, camera, rgb_msg, depth_msg, transform, "uav1/gps_origin", "uav1", rgb_msg.header.frame_id
            )
            t1 = time.perf_counter()
            floor_ops(rgb, bands)
            t2 = time.perf_counter()
            node_times.append(t1 - t0)
            floor_times.append(t2 - t1)
        blocks.append((float(np.median(node_times)), float(np.median(floor_times))))
    # the least disturbed block (the machine is shared): lowest total, both figures from that same block
    node_s, floor_s = min(blocks, key=sum)
    node_ms, floor_ms = 1000.0 * node_s, 1000.0 * floor_s
    return {
        "node_ms_per_frame": node_ms,
        "floor_ms_per_frame": floor_ms,
        "overhead_ratio": node_ms / floor_ms,
        "core_load_3_drones_30hz": DRONES * RATE_HZ * node_ms / 1000.0,
    }


if __name__ == "__main__":
    for key, value in run().items():
        print("%s: %.4f" % (key, value))
