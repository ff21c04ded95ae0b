"""In-process transport of the nodelet manager: same object inside the process, TCPROS outside, no TCP to itself."""

import os
import socket
import subprocess
import sys
import textwrap
import time

import pytest

NODE = textwrap.dedent(
    """
    import json, sys, threading, time
    import rospy
    from std_msgs.msg import String
    from perception_formation.nodelets import intraprocess

    rospy.init_node("intra_node")
    intraprocess.install()
    got, late = [], []
    sent = [String(data="m%d" % k) for k in range(5)]
    pub = rospy.Publisher("/intra/a", String, queue_size=10)
    latched = rospy.Publisher("/intra/latched", String, queue_size=1, latch=True)
    sub = rospy.Subscriber("/intra/a", String, got.append, queue_size=10)
    latched_msg = String(data="latched")
    latched.publish(latched_msg)
    late_sub = rospy.Subscriber("/intra/latched", String, late.append, queue_size=1)
    raw = []  # a subscriber of any type (Component.subscribe_bounded) gets the serialized bytes
    raw_pub = rospy.Publisher("/intra/raw", String, queue_size=10)
    raw_sub = rospy.Subscriber("/intra/raw", rospy.AnyMsg, raw.append, queue_size=10)
    threads = {"sync": [], "queued": []}  # a synchronous subscriber beside a queued one on the same topic
    sync_sub = rospy.Subscriber(
        "/intra/sync", String, lambda m: threads["sync"].append((m.data, threading.get_ident())), queue_size=1
    )
    queued_sub = rospy.Subscriber(
        "/intra/sync", String, lambda m: threads["queued"].append((m.data, threading.get_ident())), queue_size=1
    )
    intraprocess.synchronous(sync_sub)
    sync_pub = rospy.Publisher("/intra/sync", String, queue_size=1)
    deadline = time.time() + 90
    while pub.impl.get_num_connections() < 1 and time.time() < deadline:  # the external echo
        time.sleep(0.05)
    time.sleep(0.5)
    local_counted = pub.get_num_connections()
    tcp_connections = pub.impl.get_num_connections()  # now: the echo leaves once it has its 5 messages
    sleeps = []  # the burst below goes to the echo through a queued connection, which no longer yields
    real_sleep, time.sleep = time.sleep, lambda s: (sleeps.append(s), real_sleep(s))
    for msg in sent:
        pub.publish(msg)
    time.sleep = real_sleep
    raw_pub.publish(String(data="as bytes"))
    sync_pub.publish(String(data="s0"))
    sync_seen_at_return = list(threads["sync"])
    deadline = time.time() + 5
    while (len(got) < len(sent) or not late or not raw or not threads["queued"]) and time.time() < deadline:
        time.sleep(0.05)
    print(json.dumps({
        "same_objects": len(got) == len(sent) and all(a is b for a, b in zip(got, sent)),
        "order": [m.data for m in got],
        "tcp_connections": tcp_connections,
        "counted": local_counted,
        "latched_same": bool(late) and late[0] is latched_msg,
        "callerid": got[0]._connection_header["callerid"] if got else None,
        "raw": String().deserialize(raw[0]._buff).data if raw else None,
        "sync_in_publisher_thread": sync_seen_at_return == [("s0", threading.get_ident())],
        "sync_once": len(threads["sync"]) == 1,
        "yields": sleeps,
        "queued_elsewhere": [d for d, _ in threads["queued"]] == ["s0"]
        and threads["queued"][0][1] != threading.get_ident(),
    }))
    sys.stdout.flush()
    """
)


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture
def master(tmp_path):
    port = _free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_LOG_DIR=str(tmp_path / "log"))
    core = subprocess.Popen(
        ["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True,
    )  # fmt: skip
    import rosgraph

    master = rosgraph.Master("/test_intraprocess", master_uri=env["ROS_MASTER_URI"])
    deadline = time.time() + 60
    while not master.is_online():  # rostopic echo gives up at once without a master
        assert time.time() < deadline, "roscore did not come up"
        time.sleep(0.2)
    yield env
    os.killpg(core.pid, 2)
    core.wait(timeout=30)


def test_in_process_subscribers_get_the_published_objects_and_others_get_tcpros(master, tmp_path):
    import json

    echo = subprocess.Popen(
        ["rostopic", "echo", "-n", "5", "/intra/a"], env=master, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
        start_new_session=True,
    )  # fmt: skip
    node = subprocess.run([sys.executable, "-c", NODE], env=master, capture_output=True, timeout=150)
    assert node.returncode == 0, node.stderr.decode(errors="replace")[-2000:]
    result = json.loads(node.stdout.decode().strip().splitlines()[-1])
    echoed, _ = echo.communicate(timeout=20)
    assert result["same_objects"], result
    assert result["order"] == ["m0", "m1", "m2", "m3", "m4"]
    assert result["tcp_connections"] == 1  # the external echo only: no connection to itself
    assert result["counted"] == 2  # get_num_connections() counts the in-process subscriber too
    assert result["latched_same"], result
    assert result["callerid"] == "/intra_node"
    assert result["raw"] == "as bytes"  # the mission's SensFuse got no detections when AnyMsg was skipped
    # the external subscriber gets the back-to-back burst whole and in order, with no yield per message
    assert [line.split('"')[1] for line in echoed.decode().splitlines() if "data:" in line] == result["order"]
    assert result["yields"] == [], result
    # a subscriber marked synchronous runs in the publisher's thread, once; the other one on its delivery thread
    assert result["sync_in_publisher_thread"] and result["sync_once"], result
    assert result["queued_elsewhere"], result
