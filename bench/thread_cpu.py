"""CPU time of each thread of a running process (a drone's nodelet manager) over a window, named by py-spy.

py-spy's samples count a thread that waits for the CPU or the GIL as busy; /proc/<pid>/task/<tid>/stat counts
only the time the thread ran. One `py-spy dump --locals` gives each thread's Python name, the topic a TCPROS
receive thread serves and its outermost callbacks, so the table says e.g. that a manager's camera_pose thread
(render and publish) took half its CPU. Usage, beside a running bench/system_run.py:

    /usr/bin/python3 bench/thread_cpu.py $(pgrep -f 'pf_manager __log:=/tmp/pf_bench' | head -1) 15
"""

import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
import tools_venv  # noqa: E402  (tools/ is not a package)

#: frames that only wait or carry a thread: left out of a thread's label
_PLUMBING = {"run", "_bootstrap", "_bootstrap_inner", "wait", "wait_for", "recv_buff", "receive_once", "select"}
_TOPIC_LOCALS = ("resolved_topic_name", "resolved_name", "topic")


def thread_cpu_seconds(pid):
    """{tid: user + system CPU seconds} of every thread of `pid`."""
    ticks = os.sysconf("SC_CLK_TCK")
    out = {}
    for tid in os.listdir("/proc/%d/task" % pid):
        try:
            with open("/proc/%d/task/%s/stat" % (pid, tid)) as handle:
                fields = handle.read().rsplit(")", 1)[1].split()
        except OSError:
            continue  # the thread ended
        out[int(tid)] = (int(fields[11]) + int(fields[12])) / ticks
    return out


def thread_labels(pid, py_spy):
    """{tid: 'name topic [callbacks]'} from one py-spy dump of `pid`."""
    dump = subprocess.run(
        [py_spy, "dump", "--pid", str(pid), "--json", "--locals", "--nonblocking"],
        stdout=subprocess.PIPE,
        text=True,
        check=True,
    ).stdout
    labels = {}
    for thread in json.loads(dump):
        frames = thread.get("frames", [])
        topic = next(
            (
                local["repr"]
                for frame in frames
                for local in frame.get("locals") or []
                if local.get("name") in _TOPIC_LOCALS and local.get("repr")
            ),
            "",
        )
        calls = [frame["name"] for frame in frames if frame["name"] not in _PLUMBING][:4]
        labels[thread.get("os_thread_id")] = "%s %s [%s]" % (thread.get("thread_name") or "", topic, " < ".join(calls))
    return labels


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("pid", type=int)
    parser.add_argument("seconds", type=float, nargs="?", default=15.0, help="wall seconds of the window")
    args = parser.parse_args()
    labels = thread_labels(args.pid, tools_venv.executable("py-spy"))
    before, start = thread_cpu_seconds(args.pid), time.monotonic()
    time.sleep(args.seconds)
    after, wall = thread_cpu_seconds(args.pid), time.monotonic() - start
    rows = sorted(((after[t] - before.get(t, 0.0)) / wall, t) for t in after)
    total = sum(cores for cores, _ in rows)
    print("%.3f cores in all over %.1f s" % (total, wall))
    for cores, tid in reversed(rows):
        if cores >= 0.001:
            print("%6.3f %5.1f %%  %s" % (cores, 100.0 * cores / total, labels.get(tid, "(thread %d)" % tid)[:200]))


if __name__ == "__main__":
    main()
