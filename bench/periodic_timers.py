#!/usr/bin/python3
"""CPU of idle periodic callbacks in simulated time: K rospy.Timers against K callbacks of nodelets.periodic.

Starts a roscore on a free port and a /clock publisher at 500 messages per wall second (simulated time 10 ms
apart); a second process holds K idle callbacks of one kind (periods 0.2 + 0.01 i s) and measures its own CPU time
(os.times) over 8 wall seconds after 2 s of settling. Prints one JSON object: CPU seconds and microseconds per
/clock message for each kind and K = 0 (the process's own /clock subscriber alone). Run with the ROS interpreter
from a sourced workspace, under the rostest lock (flock /tmp/rostest.lock).
"""

import json
import os
import socket
import subprocess
import sys
import time

CLOCK_RATE = 500.0  # /clock messages per wall second
WINDOW = 8.0  # [s] of wall time measured


def _clock():
    import rospy
    from rosgraph_msgs.msg import Clock

    rospy.init_node("clock", disable_signals=True)
    pub = rospy.Publisher("/clock", Clock, queue_size=None)
    time.sleep(1.0)
    t, end = 0, time.time() + WINDOW + 4.0
    while time.time() < end:
        t += 10_000_000
        pub.publish(Clock(clock=rospy.Time(0, 0) + rospy.Duration(0, t)))
        time.sleep(1.0 / CLOCK_RATE)


def _holder(kind, k):
    import rospy

    rospy.set_param("/use_sim_time", True)
    rospy.init_node("timers", disable_signals=True)
    if kind == "rospy":
        held = [rospy.Timer(rospy.Duration(0.2 + 0.01 * i), lambda _event: None) for i in range(k)]
    else:
        from perception_formation.nodelets import periodic

        held = [periodic.every(0.2 + 0.01 * i, lambda _event: None) for i in range(k)]
    time.sleep(2.0)
    t0 = os.times()
    time.sleep(WINDOW)
    t1 = os.times()
    print(json.dumps({"cpu_s": (t1.user - t0.user) + (t1.system - t0.system), "held": len(held)}), flush=True)
    os._exit(0)


def main():
    if len(sys.argv) > 1:
        return _clock() if sys.argv[1] == "clock" else _holder(sys.argv[1], int(sys.argv[2]))
    k = 7
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port)
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    results = {}
    try:
        time.sleep(4.0)
        for kind, count in (("rospy", k), ("periodic", k), ("rospy", 0)):
            clock = subprocess.Popen([sys.executable, __file__, "clock"], env=env)
            out = subprocess.run([sys.executable, __file__, kind, str(count)], env=env, capture_output=True, text=True)
            clock.wait()
            cpu = json.loads(out.stdout.strip().splitlines()[-1])["cpu_s"]
            results["%s_%d" % (kind, count)] = {"cpu_s": cpu}
        base = results["rospy_0"]["cpu_s"]
        for value in results.values():
            value["us_per_clock_above_none"] = 1e6 * (value["cpu_s"] - base) / (CLOCK_RATE * WINDOW)
    finally:
        core.terminate()
        core.wait()
    print(json.dumps({"callbacks": k, "clock_per_wall_s": CLOCK_RATE, "window_s": WINDOW, "results": results}))


if __name__ == "__main__":
    main()
