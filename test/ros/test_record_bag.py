"""`roslaunch perception_formation simulation.launch record:=true` records what the report needs, references
included: its regex once named control_manager/reference_sent, which nothing publishes, and the report then showed
"0 outside / 0 non-finite" for bags without a single reference."""

import math
import os
import signal
import socket
import subprocess
import time

import rosbag
import rosgraph

UAV = "uav1"
TOPICS = ("motion_optimizer/reference", "motion_optimizer/state", "odometry/odom_main", "sens_fuse/goal")


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _wait_for_master(uri, timeout=120):
    deadline = time.time() + timeout
    while not rosgraph.Master("/test_record_bag", master_uri=uri).is_online():
        assert time.time() < deadline, "no ROS master at %s" % uri
        time.sleep(0.5)


def _call(env, service, timeout=120):
    """rosservice call, waiting for the service; returns its output."""
    proc = subprocess.run(
        ["rosservice", "call", "--wait", service],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        timeout=timeout,
    )
    output = proc.stdout.decode(errors="replace")
    assert proc.returncode == 0 and "success: True" in output, "%s: %s" % (service, output)
    return output


def _sim_time(env):
    out = subprocess.run(
        ["rostopic", "echo", "-n", "1", "/clock/clock/secs"], env=env, stdout=subprocess.PIPE, timeout=60
    ).stdout.decode()
    return int(out.split()[0])


def test_record_true_bags_the_references_with_motion_on(tmp_path):
    port = _free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_LOG_DIR=str(tmp_path / "log"))
    bag_path = str(tmp_path / "record.bag")
    with open(str(tmp_path / "launch.log"), "w") as log:
        launch = subprocess.Popen(
            [
                "roslaunch",
                "-p",
                str(port),
                "perception_formation",
                "simulation.launch",
                "uav_names:=[%s]" % UAV,
                "world:=test_4",
                "record:=true",
                "bag:=%s" % bag_path,
            ],
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            _wait_for_master(env["ROS_MASTER_URI"])
            _call(env, "/%s/uav_manager/takeoff" % UAV)
            _call(env, "/%s/trigger_motion" % UAV)
            start = _sim_time(env)
            deadline = time.time() + 120
            while _sim_time(env) < start + 8 and time.time() < deadline:
                time.sleep(0.5)
        finally:
            os.killpg(launch.pid, signal.SIGINT)  # rosbag record closes the bag on SIGINT
            try:
                launch.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(launch.pid, signal.SIGKILL)
                launch.wait()
    assert os.path.exists(bag_path), "no bag written: %s" % sorted(os.listdir(str(tmp_path)))
    with rosbag.Bag(bag_path) as bag:
        counts = {t: bag.get_message_count("/%s/%s" % (UAV, t)) for t in TOPICS}
        references = [m.reference.position for _, m, _ in bag.read_messages(["/%s/motion_optimizer/reference" % UAV])]
        recorded = set(bag.get_type_and_topic_info().topics)
    assert not any("image" in t for t in recorded), sorted(recorded)
    assert "/stub_sim/ground_truth/objects" in recorded, sorted(recorded)
    # the optimiser sends a reference every control tick (5 Hz) while motion is on: 8 s of simulated time
    assert counts["motion_optimizer/reference"] >= 30, counts
    assert all(math.isfinite(p.x) and math.isfinite(p.y) and math.isfinite(p.z) for p in references)
    assert all(counts[t] > 0 for t in TOPICS), counts
