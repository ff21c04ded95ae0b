"""The whole system, free-running: the stub simulator and N full drone stacks in search mode over the default world.

Each run (bench/system_run.py, one roscore each) lets the simulated clock run as fast as the machine allows, with
every camera in lockstep with its drone's BlobDet so that no frame is dropped (frames_answered_fraction_n* ~ 1),
and measures SIM_SECONDS of search:

- rtf_n3, rtf_n5, rtf_n10: simulated seconds per wall second;
- cpu_<process>_n*: CPU seconds (user + system, from /proc/<pid>/stat) per simulated second of the simulator, of
  the mean drone manager and of all processes; sys_share_n*: the kernel's part of the total;
- stage_<stage>_n3: CPU seconds per simulated second of each stage over all processes, from a second N = 3 run
  sampled by py-spy (bench/stage_breakdown.py; skipped with a note when py-spy cannot be installed);
- pipeline_latency_ms_<stage>_p50_n*, _p99_n*: sim-time delay from a camera image with detections to the first
  detection, estimate, goal and reference that carry it (cumulative; target for the reference: p99 <= the control
  period + 50 ms, 250 ms at 5 Hz), over the images after each drone's first goal (tools.metrics.acquisition_split);
  pipeline_latency_ms_reference_p99_with_acquisition_n*: the same over every image, the ones that waited for the
  first object's confirmation too; acquisition_s_max_n*: the longest of those waits (first image with objects ->
  first goal); the _n3_rtf1 figures: a fourth N = 3 run with the clock paced at real time (no lockstep), the
  latency as a flight sees it (rtf_n3_rtf1: the factor achieved, ~1 when the machine kept up).

Set PF_BENCH_SYSTEM_SIM_S to change the simulated seconds; PY_SPY to a py-spy executable (default: the pinned one
of the tools venv, tools/tools_venv.py).
"""

import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
#: run_all.py: no second run beside busy processes (this benchmark loads the machine itself)
LOADED = False
SIM_SECONDS = float(os.environ.get("PF_BENCH_SYSTEM_SIM_S", "20"))
TEAMS = (3, 5, 10)
ROS_PY = "/usr/bin/python3"
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tools"))
import tools_venv  # noqa: E402  (tools/ is not a package)


def find_py_spy():
    """$PY_SPY, else the pinned py-spy of the tools venv (installed on first use); None if it cannot be had."""
    candidate = os.environ.get("PY_SPY")
    if candidate:
        return candidate if os.access(candidate, os.X_OK) else None
    try:
        return tools_venv.executable("py-spy")
    except (OSError, subprocess.CalledProcessError) as err:
        print("   (py-spy could not be installed: %s)" % err, file=sys.stderr)
        return None


def system_run(n, profile_dir=None, py_spy=None, rtf=None):
    cmd = [ROS_PY, os.path.join(HERE, "system_run.py"), "--uavs", str(n), "--sim-seconds", str(SIM_SECONDS)]
    if rtf is not None:
        cmd += ["--rtf", str(rtf)]
    if profile_dir:
        cmd += ["--profile", profile_dir, "--py-spy", py_spy]
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True, timeout=3600).stdout
    return json.loads(out.strip().splitlines()[-1])


def summarise(result, n):
    cpu = result["cpu_per_sim_s"]
    total = {name: v["user"] + v["system"] for name, v in cpu.items()}
    managers = [v for name, v in total.items() if name.endswith("pf_manager")]
    system = sum(v["system"] for v in cpu.values())
    out = {
        "rtf_n%d" % n: result["rtf"],
        "cpu_stub_sim_n%d" % n: total.get("stub_sim", 0.0),
        "cpu_manager_mean_n%d" % n: sum(managers) / len(managers) if managers else 0.0,
        "cpu_total_n%d" % n: sum(total.values()),
        "sys_share_n%d" % n: system / sum(total.values()) if sum(total.values()) else 0.0,
        "frames_answered_fraction_n%d" % n: result["frames_answered_fraction"],
        "control_ticks_per_sim_s_n%d" % n: result["control_ticks_per_sim_s"],
    }
    out.update(latency_figures(result, "n%d" % n))
    return out


def latency_figures(result, suffix):
    """The pipeline latency per stage (images after each drone's first goal), the reference's p99 with the
    acquisition's images counted in, and the longest acquisition [s] (first image with objects -> first goal)."""
    out = {}
    for stage, lat in result["pipeline_latency_ms"].items():
        out["pipeline_latency_ms_%s_p50_%s" % (stage, suffix)] = lat["p50"]
        out["pipeline_latency_ms_%s_p99_%s" % (stage, suffix)] = lat["p99"]
    every = result["pipeline_latency_ms_with_acquisition"]["reference"]["p99"]
    out["pipeline_latency_ms_reference_p99_with_acquisition_%s" % suffix] = every
    acquisitions = [a for a in result["acquisition_s"].values() if a is not None]
    out["acquisition_s_max_%s" % suffix] = max(acquisitions) if acquisitions else None
    return out


def stage_totals(result):
    totals = {}
    for stages in result.get("stages", {}).values():
        for stage, value in stages.items():
            totals[stage] = totals.get(stage, 0.0) + value
    return {"stage_%s_n3" % stage: value for stage, value in sorted(totals.items())}


def run():
    out = {}
    for n in TEAMS:
        out.update(summarise(system_run(n), n))
    # The latency again with the clock paced at real time, as in flight: in lockstep the clock runs on to the next
    # frame while a drone processes the last one, so every stage's sim-time delay there is rounded up to frames.
    paced = system_run(3, rtf=1.0)
    out["rtf_n3_rtf1"] = paced["rtf"]
    out.update(latency_figures(paced, "n3_rtf1"))
    py_spy = find_py_spy()
    if py_spy is None:
        print("   (no py-spy: no stage breakdown)", file=sys.stderr)
        return out
    directory = tempfile.mkdtemp(prefix="pf_bench_profile_")
    profiled = system_run(3, directory, py_spy)
    out["rtf_n3_profiled"] = profiled["rtf"]
    out.update(stage_totals(profiled))
    for name, stages in sorted(profiled.get("stages", {}).items()):
        out["stages_by_process_n3/%s" % name] = {k: round(v, 4) for k, v in stages.items() if v > 0}
    return out


if __name__ == "__main__":
    for key, value in run().items():
        print("%s: %s" % (key, value))
