"""The mission's process control: the roslaunch command line, and stopping a whole process group."""

import os
import subprocess
import sys
import time

from perception_formation.tools.launcher import free_port, roslaunch_command, stop_process_group


def test_roslaunch_command_runs_its_own_master_on_the_port():
    cmd = roslaunch_command(11999, "perception_formation", "simulation.launch", {"world": "w", "rtf": 0.5})
    assert cmd == [
        "roslaunch",
        "-p",
        "11999",
        "--screen",
        "perception_formation",
        "simulation.launch",
        "world:=w",
        "rtf:=0.5",
    ]


def test_free_port_is_a_user_port():
    assert 1024 < free_port() < 65536


def _group(script, **kwargs):
    return subprocess.Popen([sys.executable, "-c", script], preexec_fn=os.setsid, **kwargs)


def _alive(pid):
    """Running (not exited, and not a zombie waiting to be reaped)."""
    try:
        with open("/proc/%d/stat" % pid) as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _ends_within(pid, seconds):
    """Whether the process has ended (or is a zombie) within `seconds`."""
    deadline = time.time() + seconds
    while _alive(pid) and time.time() < deadline:
        time.sleep(0.05)
    return not _alive(pid)


def _parent_with_a_child_ending_with_it(ignore_sigint):
    """A process group whose parent starts a sleeping child the way the mission starts its processes; returns the
    parent and the child's pid."""
    parent = _group(
        ("import signal; signal.signal(signal.SIGINT, signal.SIG_IGN); " if ignore_sigint else "")
        + "import subprocess, sys, time; "
        "from perception_formation.tools.launcher import own_group_ending_with_parent; "
        "c = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'], "
        "preexec_fn=own_group_ending_with_parent); "
        "print(c.pid, flush=True); time.sleep(60)",
        stdout=subprocess.PIPE,
    )
    return parent, int(parent.stdout.readline())


def test_stop_reaches_the_children_of_the_group():
    # The parent starts a child that sleeps; SIGINT to the group ends both, not only the parent.
    parent = _group(
        "import subprocess, sys; "
        "c = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)']); "
        "print(c.pid, flush=True); c.wait()",
        stdout=subprocess.PIPE,
    )
    child = int(parent.stdout.readline())
    assert _alive(child)
    stop_process_group(parent, timeout=10)
    parent.stdout.close()
    assert parent.returncode is not None
    assert _ends_within(child, 5.0)


def test_a_process_that_ignores_sigint_is_killed_after_the_timeout():
    stubborn = _group("import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); time.sleep(60)")
    time.sleep(0.5)
    start = time.time()
    stop_process_group(stubborn, timeout=1.0)
    assert stubborn.returncode == -9 and time.time() - start < 5.0
    assert not _alive(stubborn.pid)
    stop_process_group(stubborn, timeout=1.0)  # an exited process is left alone


def test_a_child_of_a_killed_parent_gets_sigint_and_ends():
    # The mission starts its recorder and simulation this way: a mission killed by SIGKILL (a test's timeout)
    # must not leave them running. The parent is killed before it can stop its child.
    parent, child = _parent_with_a_child_ending_with_it(ignore_sigint=False)
    assert _alive(child) and os.getpgid(child) == child  # in its own group: the parent's SIGINT does not reach it
    parent.kill()
    parent.wait()
    parent.stdout.close()
    assert _ends_within(child, 5.0)


def test_a_child_started_with_sigint_ignored_still_ends_with_its_parent():
    # A CI job started in the background inherits SIGINT ignored; the mission's processes must not.
    parent, child = _parent_with_a_child_ending_with_it(ignore_sigint=True)
    assert _alive(child)
    parent.kill()
    parent.wait()
    parent.stdout.close()
    assert _ends_within(child, 5.0)
