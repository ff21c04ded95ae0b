#!/usr/bin/python3
"""The default mission flown with each optimiser variant: the third scenario of docs/control.md's closed loop.

For every variant (default: legacy_v2, then irprop_plus), one after the other: simulation.launch is started exactly
as `mission` starts it (mission_cli.launch_configuration: same world, drones, seed, search speed), with
`motion_optimizer/variant` added to its custom_config, and the real mission CLI drives it
(`rosrun perception_formation mission --attach`, as mission.test does). From each mission's metrics.json and bag
the table of docs/control.md is printed: time to formation, each drone's time to within 0.5 m of its slot, peak
speed and overshoot after the form-formation command, formation RMS, minimum separation, centroid error.

Run from a sourced workspace with the ROS interpreter:
`/usr/bin/python3 bench/mission_variants.py --out /tmp/mission_variants [--seed 0] [--variants legacy_v2 irprop_plus]`
(each mission takes 2-10 wall minutes, depending on the machine's load).
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

from perception_formation.control.optimizer import VARIANTS
from perception_formation.tools import mission_cli
from perception_formation.tools.analysis import Analysis
from perception_formation.tools.bag import read_bag
from perception_formation.tools.launcher import SystemLauncher
from perception_formation.tools.metrics import SLOT_TOLERANCE_M

#: the thesis' circle search, in which docs/control.md's closed-loop figures were measured (the mission's default
#: is the coverage search)
SEARCH = ["--search", "circle"]


def launch_configuration(variant, seed, uavs, world):
    """mission's own launch arguments and configs, with the optimiser variant added to the custom_config."""
    args = mission_cli.parse_args(SEARCH + ["--seed", str(seed), "--world", world, "--uavs"] + list(uavs))
    launch_args, configs = mission_cli.launch_configuration(args)
    name, params = configs["custom_config"]
    params["motion_optimizer"]["variant"] = variant
    configs["custom_config"] = (name, params)
    return launch_args, configs


def fly(variant, seed, uavs, world, out):
    """One mission with `variant`; the mission CLI's exit code."""
    os.makedirs(out, exist_ok=True)
    launcher = SystemLauncher(
        out, "perception_formation", "simulation.launch", *launch_configuration(variant, seed, uavs, world)
    )
    launcher.start()  # also points this process' ROS_MASTER_URI at the launch's master
    try:
        launcher.wait_for_sim_time(timeout=60.0)
        cmd = (
            ["rosrun", "perception_formation", "mission", "--attach"] + SEARCH + ["--seed", str(seed), "--world", world]
        )
        cmd += ["--uavs"] + list(uavs) + ["--out", out]
        print("[mission_variants] %s: %s" % (variant, " ".join(cmd)), flush=True)
        with open(os.path.join(out, "mission.log"), "w") as log:
            return subprocess.call(cmd, env=dict(os.environ), stdout=log, stderr=subprocess.STDOUT)
    finally:
        launcher.stop()


#: [s] after the form-formation command, the start of the window of the steady slot error
STEADY_AFTER_S = 10.0


def approach_metrics(analysis):
    """Per drone, from the form-formation command to the hold end: time after which it stays within 0.5 m of its
    slot (a drone can pass through the tolerance while the slots are being reassigned), peak horizontal speed,
    overshoot (largest distance past the final slot along the line from the position at the command; none for a
    drone already in its slot) and the RMS slot error from STEADY_AFTER_S after the command to the hold end (the
    mission's own hold window starts when its check first sees the formation, at different times in different
    runs)."""
    tl, grid = analysis.timeline, analysis.grid
    out = {}
    if tl.command is None or len(grid) == 0:
        return out
    end = tl.hold_end if tl.hold_end is not None else grid[-1]
    window = (grid >= tl.command) & (grid <= end)
    steady = (grid >= tl.command + STEADY_AFTER_S) & (grid <= end)
    for u in analysis.uavs:
        err = analysis.slot_err[u]
        with np.errstate(invalid="ignore"):
            outside = np.nonzero(window & ~(err <= SLOT_TOLERANCE_M))[0]
        first_in = tl.command if len(outside) == 0 else grid[outside[-1]] + (grid[1] - grid[0])
        path = analysis.paths[u]
        sel = (path.t >= tl.command) & (path.t <= end)
        t, p = path.t[sel], path.p[sel, :2]
        speed = np.hypot(*np.diff(p, axis=0).T) / np.diff(t) if len(t) > 1 else np.zeros(0)
        slots = analysis.slot_tracks[u]
        overshoot = None
        if len(slots) and len(p):
            final = slots.p[-1, :2]
            approach = final - p[0]
            norm = np.linalg.norm(approach)
            if norm > SLOT_TOLERANCE_M:
                overshoot = float(max(0.0, np.max((p - final) @ (approach / norm))))
        steady_err = err[steady][np.isfinite(err[steady])]
        out[u] = {
            "time_to_slot_s": float(first_in - tl.command) if first_in <= end else None,
            "peak_speed_mps": float(np.max(speed)) if len(speed) else None,
            "overshoot_m": overshoot,
            "steady_rms_m": float(np.sqrt(np.mean(steady_err**2))) if len(steady_err) else None,
        }
    return out


def summary(out):
    """The table row's numbers of the mission in `out` (its metrics.json and bag)."""
    with open(os.path.join(out, "metrics.json")) as handle:
        m = json.load(handle)
    analysis = Analysis(read_bag(os.path.join(out, "mission.bag")))
    return m, approach_metrics(analysis)


def fmt(value, spec="%.2f"):
    return "-" if value is None else spec % value


def print_table(rows):
    print(
        "| optimiser | success | time to formation [s] | per drone, settled within 0.5 m [s] | peak speed [m/s] "
        "| overshoot [m] | formation RMS, hold [m] | slot error RMS, %.0f s after the command to the hold end [m] "
        "| min separation [m] | centroid error [m] | real-time factor |" % STEADY_AFTER_S
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for variant, m, per in rows:
        names = sorted(per)
        print(
            "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |"
            % (
                variant,
                m.get("mission_success"),
                fmt(m.get("time_to_formation_s")),
                " / ".join(fmt(per[u]["time_to_slot_s"]) for u in names),
                fmt(max([per[u]["peak_speed_mps"] or 0.0 for u in names] or [None])),
                fmt(max([per[u]["overshoot_m"] or 0.0 for u in names] or [None])),
                fmt(m.get("formation_rms_error_m"), "%.3f"),
                " / ".join(fmt(per[u]["steady_rms_m"], "%.3f") for u in names),
                fmt(m.get("min_pairwise_distance_m")),
                fmt(m.get("centroid_error_m"), "%.3f"),
                fmt(m.get("achieved_real_time_factor")),
            )
        )


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="folder; each variant's mission goes to OUT/<variant>")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--world", default="grass_plane_color_boxes")
    parser.add_argument("--uavs", nargs="+", default=["uav1", "uav2", "uav3"])
    parser.add_argument("--variants", nargs="+", default=["legacy_v2", "irprop_plus"], choices=VARIANTS)
    parser.add_argument("--table-only", action="store_true", help="only print the table of missions already flown")
    args = parser.parse_args(argv)
    rows, code = [], 0
    for variant in args.variants:
        out = os.path.join(os.path.abspath(args.out), variant)
        if not args.table_only:
            result = fly(variant, args.seed, args.uavs, args.world, out)
            print("[mission_variants] %s: mission exit code %d (%s)" % (variant, result, out), flush=True)
            code = code or result
        m, per = summary(out)
        rows.append((variant, m, per))
    print_table(rows)
    return code


if __name__ == "__main__":
    sys.exit(main())
