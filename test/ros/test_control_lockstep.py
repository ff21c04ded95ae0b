"""The control lockstep holds the simulated clock (real roscore, real stub_sim, the drone faked by lockstep_driver).

stub_sim runs free-running in lockstep for one drone (simulation.launch rtf:=0 lockstep:=true, the simulator
alone). The driver answers every camera frame, and the drone's control ticks at 5 Hz of sim time for CLAIMS ticks,
then no more ticks: the clock must stop at the next due tick plus the schedule's slack (sim.tick_schedule) for
lockstep_timeout of wall time, then move on with the warning naming the drone. Without a master: ControlLockstep
refuses a claim stamped far ahead of the clock.
"""

import json
import os
import socket
import subprocess
import sys
import time
from types import SimpleNamespace

import rospy
import yaml

from perception_formation.nodelets import control_lockstep
from perception_formation.sim.tick_schedule import GAPS, SLACK_STEPS

UAV = "uav1"
PERIOD = 0.2  # [s] MotionOptimizer's 5 Hz tick
STEP = 0.01  # [s] stub_sim's physics step (PHYSICS_RATE 100 Hz)
CLAIMS = 12  # ticks answered: more than GAPS + 1, so the schedule learnt its period from a full window
TIMEOUT = 2.0  # [s] lockstep_timeout: long against the machine's jitter, short for the test
AFTER = TIMEOUT + 8.0  # [s] wall time the driver runs on after its last claim
DRIVER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "lockstep_driver.py")


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _stop(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, 2)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)
            proc.wait(timeout=10)


def _run_driver(tmp_path):
    """Start roscore, the simulator and the driver; the driver's JSON, and the simulator's output."""
    port = _free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_LOG_DIR=str(tmp_path / "log"))
    config = tmp_path / "sim.yaml"
    # a small camera: the frames only pace the clock here
    config.write_text(yaml.safe_dump({"lockstep_timeout": TIMEOUT, "camera": {"width": 64, "height": 48}}))
    launch = ["roslaunch", "perception_formation", "simulation.launch", "uav_names:=[%s]" % UAV, "start_uavs:=false"]
    launch += ["diagnostics:=false", "rtf:=0", "lockstep:=true", "sim_config:=%s" % config]
    procs = []
    with open(tmp_path / "sim.out", "wb") as sim_log:
        try:
            procs.append(subprocess.Popen(["roscore", "-p", str(port)], env=env, **_quiet(subprocess.DEVNULL)))
            import rosgraph

            master = rosgraph.Master("/test_control_lockstep", master_uri=env["ROS_MASTER_URI"])
            deadline = time.time() + 60
            while not master.is_online():
                assert time.time() < deadline, "roscore did not come up"
                time.sleep(0.2)
            procs.append(subprocess.Popen(launch, env=env, **_quiet(sim_log)))
            command = [sys.executable, DRIVER, UAV, str(PERIOD), str(CLAIMS), str(AFTER)]
            driver = subprocess.run(command, env=env, capture_output=True, timeout=240)
        finally:
            for proc in reversed(procs):
                _stop(proc)
    sim_output = (tmp_path / "sim.out").read_text(errors="replace")
    assert driver.returncode == 0, driver.stderr.decode(errors="replace")[-2000:] + sim_output[-2000:]
    return json.loads(driver.stdout.decode().strip().splitlines()[-1]), sim_output


def _quiet(out):
    """Popen arguments: output to `out`, in its own process group (stopped as a whole)."""
    return dict(stdout=out, stderr=subprocess.STDOUT, start_new_session=True)


def test_the_clock_waits_for_a_silent_control_tick_until_the_timeout(tmp_path):
    result, sim_output = _run_driver(tmp_path)
    claims, trace, stopped = result["claims"], result["trace"], result["stopped_wall"]
    assert len(claims) == CLAIMS and stopped is not None, (result["frames"], claims, sim_output[-2000:])
    last = claims[-1]
    # the schedule's period is the mean of its last GAPS gaps (skipped ticks left out): between these two
    gaps = [b - a for a, b in zip(claims, claims[1:])][-GAPS:]
    highest = last + max(gaps) + SLACK_STEPS * STEP + 1e-6
    lowest = last + min(gaps) + (SLACK_STEPS - 1) * STEP - 1e-6

    # while the ticks were answered the clock never waited for a timeout
    answered = [(w, c) for w, c in trace if w <= stopped]
    longest = max(b[0] - a[0] for a, b in zip(answered, answered[1:]))
    assert longest < 0.5 * TIMEOUT, "the clock stood %.2f s while every tick was answered" % longest

    after = [(w, c) for w, c in trace if w > stopped]
    released = next(((w, c) for w, c in after if c > highest), None)
    assert released is not None, "the clock never passed the silent tick: %s" % (after[-3:],)
    held = max((c for w, c in after if w < released[0]), default=None)
    assert lowest <= held <= highest, (last, gaps, held)
    hold = released[0] - stopped
    assert hold >= TIMEOUT, "the clock passed the silent tick %.2f s after the last claim, before the timeout" % hold
    assert hold <= TIMEOUT + 5.0, "the clock stood %.2f s, the timeout is %.1f s" % (hold, TIMEOUT)
    # and it moves on: a second of sim time past the silent tick, with the warning naming the drone
    assert trace[-1][1] > highest + 1.0, trace[-1]
    stalls = [(w, text) for w, text in result["warnings"] if "control tick" in text]
    assert [text for w, text in stalls if w <= stopped] == [], stalls
    assert len(stalls) == 1 and UAV in stalls[0][1] and "%.1f s" % TIMEOUT in stalls[0][1], result["warnings"]
    print(
        "last claim %.3f s, held at %.3f s (bounds %.3f..%.3f), released after %.2f s wall (timeout %.1f s), "
        "%d frames answered, clock at %.2f s at the end"
        % (last, held, lowest, highest, hold, TIMEOUT, result["frames"], trace[-1][1])
    )


def _claim(stamp):
    return SimpleNamespace(header=SimpleNamespace(stamp=rospy.Time.from_sec(stamp)))


def test_a_claim_far_ahead_of_the_clock_is_refused_with_a_warning(monkeypatch):
    callbacks, warnings = {}, []

    def subscriber(topic, msg_class, callback, callback_args, queue_size):
        callbacks[callback_args] = callback
        return SimpleNamespace(unregister=lambda: None)

    monkeypatch.setattr(rospy, "Subscriber", subscriber)
    monkeypatch.setattr(rospy, "logwarn", warnings.append)
    lockstep = control_lockstep.ControlLockstep([UAV, "uav2"], "motion_optimizer/claim", 0.05)
    for k in range(1, CLAIMS + 1):  # uav1 ticks on time; uav2 never answers (never waited for)
        callbacks[UAV](_claim(PERIOD * k), UAV)
        lockstep.wait(PERIOD * k + STEP, STEP)
    assert warnings == []
    for _ in range(2):  # a claim stamped in wall time: refused, one warning (throttled) naming the drone
        callbacks[UAV](_claim(1.7e9), UAV)
    assert len(warnings) == 1 and UAV + "'s claim" in warnings[0] and "ahead of the simulator's clock" in warnings[0]
    # the next tick is still waited for: the silent tick holds the clock until the timeout, then the stall warning
    start = time.monotonic()
    lockstep.wait(PERIOD * (CLAIMS + 1) + (SLACK_STEPS + 1) * STEP, STEP)
    assert time.monotonic() - start >= 0.05
    assert len(warnings) == 2 and "did not answer within" in warnings[1] and UAV in warnings[1]
