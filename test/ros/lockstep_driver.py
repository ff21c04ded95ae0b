"""The drone side of test_control_lockstep, run as its own node: answers every camera frame of one drone and its
control ticks for a while, then its frames only; prints what it saw as one JSON line.

Like BlobDet it answers each frame with a DetectionArray stamped at the frame's stamp (what nodelets.camera_lockstep
counts as an answer); like MotionOptimizer's sim-time timer it publishes a claim stamped at the first clock value it
sees at or after each multiple of the period.

argv: uav, period [s], claims to answer, wall seconds to run at most after the last claim.
"""

import json
import sys
import threading
import time

import rospy
from rosgraph_msgs.msg import Clock, Log
from sensor_msgs.msg import Image

from perception_formation.msg import DetectionArray, FormationClaim


def main():
    uav, period, claims, after = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
    rospy.init_node("lockstep_driver", disable_signals=True)
    lock = threading.Lock()
    state = {"frames": 0, "next_tick": None, "claims": [], "stopped_wall": None}
    trace = []  # (wall [s], clock [s]) of every /clock message
    warnings = []  # (wall [s], text) of the simulator's warnings
    det_pub = rospy.Publisher("/%s/blob_det/detections" % uav, DetectionArray, queue_size=10)
    claim_pub = rospy.Publisher("/%s/motion_optimizer/claim" % uav, FormationClaim, queue_size=10)

    def on_image(msg):
        det_pub.publish(DetectionArray(header=msg.header, uav_name=uav))
        with lock:
            state["frames"] += 1

    def on_clock(msg):
        now = msg.clock.to_sec()
        with lock:
            trace.append((time.monotonic(), now))
            tick = state["next_tick"]
            if tick is None or now < tick - 1e-9 or state["stopped_wall"] is not None:
                return
            while state["next_tick"] <= now + 1e-9:
                state["next_tick"] += period
            state["claims"].append(now)
            claim_pub.publish(FormationClaim(header=rospy.Header(stamp=msg.clock), uav_name=uav))
            if len(state["claims"]) == claims:
                state["stopped_wall"] = time.monotonic()

    def on_log(msg):
        if msg.level >= Log.WARN and msg.name == "/stub_sim":
            with lock:
                warnings.append((time.monotonic(), msg.msg))

    rospy.Subscriber("/rosout", Log, on_log, queue_size=100)
    deadline = time.monotonic() + 60.0
    # the simulator's lockstep subscribers first: a frame sent before its answer can arrive waits the timeout
    while (det_pub.get_num_connections() < 1 or claim_pub.get_num_connections() < 1) and time.monotonic() < deadline:
        time.sleep(0.05)
    rospy.Subscriber("/%s/rgbd_down/color/image_raw" % uav, Image, on_image, queue_size=5)
    rospy.Subscriber("/clock", Clock, on_clock, queue_size=1000)
    while time.monotonic() < deadline:  # the frames are in lockstep: the clock now runs as fast as they are answered
        with lock:
            if state["frames"] >= 3 and trace:
                state["next_tick"] = period * (int(trace[-1][1] / period) + 1)
                break
        time.sleep(0.05)
    while time.monotonic() < deadline + 60.0:
        with lock:
            stopped = state["stopped_wall"]
        if stopped is not None and time.monotonic() > stopped + after:
            break
        time.sleep(0.05)
    with lock:
        result = dict(state, trace=trace, warnings=warnings, wall_end=time.monotonic())
    print(json.dumps(result))
    sys.stdout.flush()
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
