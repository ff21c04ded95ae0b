"""Benchmark `stub_sim`: time to render one RGB-D frame (640x480) and what three drones at 30 Hz cost.

The figure includes the ROS-free part of publishing (the bytes of the colour and depth images), rendered from a
tilted, moving pose over the thesis world, on one OpenCV thread (as the StubSim node runs it).
"""

import os
import sys
import time

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from perception_formation.perception.sensor_model import RGBDSensorModel  # noqa: E402
from perception_formation.sim.flight import rotation_from_tilt  # noqa: E402
from perception_formation.sim.renderer import CameraPose, RGBDRenderer  # noqa: E402
from perception_formation.sim.simulation import CAMERA_OFFSET_FCU  # noqa: E402
from perception_formation.sim.world import load_world  # noqa: E402

WORLD = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "config", "worlds", "grass_plane_color_boxes.yaml"
)
FRAMES = 150


def run():
    cv2.setNumThreads(1)
    world = load_world(WORLD)
    renderer = RGBDRenderer(world, RGBDSensorModel.realsense_d435(640, 480), seed=0)
    poses = []
    for i in range(FRAMES):
        a = 2.0 * np.pi * i / FRAMES
        rot = rotation_from_tilt(np.array([1.5 * np.cos(a), 1.5 * np.sin(a), 9.81]), a)
        poses.append(CameraPose.from_body([5.0 + 2.0 * np.cos(a), 5.0 + 2.0 * np.sin(a), 3.0], rot, CAMERA_OFFSET_FCU))
    renderer.render(poses[0])
    best = float("inf")
    for _ in range(3):  # the best of three passes: the machine is shared
        start = time.process_time()
        for pose in poses:
            rgb, depth = renderer.render(pose)
            rgb.tobytes()
            depth.astype("<u2").tobytes()
        best = min(best, (time.process_time() - start) / FRAMES)
    return {
        "render_ms_per_frame": round(best * 1000.0, 3),
        "cores_for_3_drones_30hz": round(3 * 30 * best, 4),
    }


if __name__ == "__main__":
    for key, value in run().items():
        print("%s: %s" % (key, value))
