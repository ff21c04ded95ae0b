"""Per-stage shares of a py-spy raw profile (`py-spy record --nonblocking --format raw`).

Every sample (a stack, outermost frame first) is given to the stage of its innermost frame that any rule names;
rules are tried in the order of STAGES for each frame, so a callback's own work counts for its component while the
tf lookup, the publish or the deserialisation it calls counts for that stage. Samples no rule names are `other`
(rospy's bookkeeping threads, logging, XML-RPC). A sample whose innermost frame waits (a condition, a sleep, a
select) is `idle` and left out: py-spy's --nonblocking mode counts a thread that is runnable but not running (on a
loaded machine, many) as active. The shares are therefore multiplied by the CPU time /proc measured, not used as
times themselves.
"""

import collections

#: (stage, substrings of a frame "function (file:line)"), tried in this order on each frame.
STAGES = (
    ("render", ("sim/renderer.py",)),
    ("tf", ("tf2_ros/", "tf2_py", "tf2_msgs", "_publish_tf")),
    ("clock", ("simtime.py", "_publish_clock")),
    ("receive_deserialise", ("deserialize", "receive_once", "recv_buff", "read_messages", "receive_loop")),
    ("serialise_publish", ("serialize", "write_data", "publish (", "_publish_camera", "tobytes")),
    ("blob_det", ("nodelets/blob_det.py", "perception/", "message_filters")),
    ("sens_fuse", ("nodelets/sens_fuse.py", "fusion/")),
    ("motion_optimizer", ("nodelets/motion_optimizer.py", "control/")),
    ("physics", ("sim/simulation.py", "sim/flight.py", "sim/control_interface.py", "stub_sim.py")),
)
NAMES = tuple(name for name, _ in STAGES) + ("other",)
#: Functions that only wait: an innermost frame in one of them is an idle thread.
IDLE = frozenset(("wait", "wait_for", "select", "sleep", "accept", "join", "_wait_for_tstate_lock", "poll"))


def classify(frames):
    """Stage of one stack (list of frame strings, outermost first); "idle" when it only waits."""
    if not frames:
        return "idle"
    if frames[-1].split(" (", 1)[0].rsplit(".", 1)[-1] in IDLE:
        return "idle"
    for frame in reversed(frames):
        for stage, needles in STAGES:
            if any(needle in frame for needle in needles):
                return stage
    return "other"


def stage_counts(lines):
    """{stage: samples} of py-spy raw lines ("frame;frame;... count")."""
    counts = collections.Counter({name: 0 for name in NAMES})
    for line in lines:
        line = line.rstrip("\n")
        if not line:
            continue
        stack, _, count = line.rpartition(" ")
        try:
            samples = int(count)
        except ValueError:
            continue
        stage = classify(stack.split(";"))
        if stage != "idle":
            counts[stage] += samples
    return counts


def aggregate_raw(path):
    """{stage: share of the samples} of one raw profile file (all zero when it holds none)."""
    try:
        with open(path) as handle:
            counts = stage_counts(handle)
    except OSError:
        counts = collections.Counter({name: 0 for name in NAMES})
    total = sum(counts.values())
    return {name: (counts[name] / total if total else 0.0) for name in NAMES}
