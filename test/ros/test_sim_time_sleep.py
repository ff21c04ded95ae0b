"""Sim-time sleeps of the nodelet manager (nodelets.sim_time_sleep): woken at their deadline, not per clock message.

Runs in a child process (the module patches rospy for the whole process) without a master: the clock is driven
by calling rospy's /clock callback target directly, as the /clock subscriber does.
"""

import json
import subprocess
import sys
import textwrap

CHILD = textwrap.dedent(
    """
    import json, threading, time
    import genpy, rospy, rospy.impl.simtime
    from perception_formation.nodelets import sim_time_sleep

    rospy.rostime.set_rostime_initialized(True)
    rospy.rostime._set_rostime(rospy.rostime.Time(0))  # what init_node does with /use_sim_time
    sim_time_sleep.install()
    clock = rospy.impl.simtime._set_rostime
    out = {}

    def advance(t, pause=0.005):
        clock(genpy.Time.from_sec(t))
        time.sleep(pause)

    def run(target):
        thread = threading.Thread(target=target, daemon=True)
        thread.start()
        time.sleep(0.05)
        return thread

    # a sleep started before the first clock message waits for it, then for its duration
    woke = []
    t = run(lambda: (rospy.sleep(0.1), woke.append(rospy.get_time())))
    out["before_first_clock_alive"] = t.is_alive()
    advance(1.0)
    for k in range(1, 20):
        advance(1.0 + 0.01 * k)
        if woke:
            break
    t.join(1.0)
    out["first"] = woke

    # a 0.25 s sleep from t = 2.0 with a 100 Hz clock: only the clock value at or after 2.25 wakes it
    events = []
    original = sim_time_sleep._wake
    def counting(now_ns):
        before = len(sim_time_sleep._heap)
        original(now_ns)
        events.append(before - len(sim_time_sleep._heap))
    sim_time_sleep._wake = counting
    advance(2.0)
    woke = []
    t = run(lambda: (rospy.sleep(0.25), woke.append(rospy.get_time())))
    alive_at = {}
    for k in range(1, 30):
        advance(2.0 + 0.01 * k)
        alive_at[k] = t.is_alive()
    t.join(1.0)
    out["second"] = woke
    out["alive_before_deadline"] = all(alive_at[k] for k in range(1, 25))
    out["woken_entries"] = sum(events)
    sim_time_sleep._wake = original

    # a Rate at 10 Hz fires at 10 Hz of simulated time
    ticks = []
    def loop():
        rate = rospy.Rate(10.0)
        for _ in range(5):
            rate.sleep()
            ticks.append(rospy.get_time())
    advance(3.0)
    t = run(loop)
    for k in range(1, 80):
        advance(3.0 + 0.01 * k, 0.002)
    t.join(1.0)
    out["ticks"] = ticks

    # the clock moving backwards ends the sleep with rospy's exception
    result = []
    def back():
        try:
            rospy.sleep(5.0)
            result.append("returned")
        except rospy.exceptions.ROSTimeMovedBackwardsException:
            result.append("backwards")
    advance(10.0)
    t = run(back)
    advance(4.0)
    t.join(1.0)
    out["backwards"] = result

    # wall-clock sleeps are rospy's own
    rospy.rostime.switch_to_wallclock()
    start = time.time()
    rospy.sleep(0.05)
    out["wall_sleep_s"] = time.time() - start
    print(json.dumps(out))
    """
)


def test_sleeps_wake_at_their_deadline_only():
    proc = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["before_first_clock_alive"] is True
    assert len(out["first"]) == 1 and abs(out["first"][0] - 1.10) < 1e-6
    assert len(out["second"]) == 1 and abs(out["second"][0] - 2.25) < 1e-6
    assert out["alive_before_deadline"] is True
    assert out["woken_entries"] == 1  # the one sleeper, once: not at every clock step
    assert len(out["ticks"]) == 5
    gaps = [b - a for a, b in zip(out["ticks"], out["ticks"][1:])]
    assert all(abs(g - 0.1) < 0.0151 for g in gaps), gaps
    assert out["backwards"] == ["backwards"]
    assert 0.04 <= out["wall_sleep_s"] < 0.5
