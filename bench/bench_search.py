"""The cooperative coverage search against its bound (issue 14): whole missions, ground truth from the world.

Each run is the `mission` command (its own roscore, stub simulator and drone stacks) with --search coverage over
the default world at the field speed 0.444 m/s, with N = 3 and N = 5 drones and SEEDS seeds each, free-running in
lockstep (`--rtf 0`, as the mission rostests: the clock waits for every camera frame and control tick, so the load
of the machine changes the wall time, not the figures; paced at real time before 2026-12-24 11:00 UTC, where a
loaded machine made the drones' control lag and the search longer). Each mission prints a progress line. From each run's
metrics.json:

- search_s_n*: the search phase (search start to the form-formation command), mean over the seeds;
- ratio_to_bound_n*: search phase / bound, bound = covered area / (N * swath * speed), the time N drones sweeping
  the camera's whole swath (the D435 model at 5 m: 5.2 m across the lanes) would need, ignoring turns and transits;
  the covered area is the union of the regions the drones' maps covered (coverage_seen_area_m2); mean;
- all_found_n*: share of the runs in which every detectable object was detected (time_to_all_detected_s known);
- time_to_all_detected_s_n*: mean of the runs in which all were found.

The search region is the disc of SEARCH_RADIUS_M[n] around the drones' recorded centroid: the mission's default 6 m
for 3 drones; 9 m for 5, whose take-off centroid (-1.2, -2.4) lies 7.2 m from the nearest of the world's objects
(with 6 m the region holds none of them and the mission ends with "no objects found", without a search phase).
A run without a search phase is counted in runs_n* but not in the means; its mission's last lines go to stderr.

Set PF_BENCH_SEARCH_SEEDS to the number of seeds (default 5); PF_BENCH_SEARCH_TEAMS to e.g. "3" for one team.

`bench_search.py --ros-free` flies the same missions without ROS in a few seconds (ros_free_mission), to compare
changes of the coverage core before the whole missions: point-mass drones at first order behind their goal points
(1 m/s at most, no safety filter or neighbour avoidance), summaries shared every 0.5 s, an object detected when it
lies in a camera footprint as the coverage map marks it, and the mission's follow-up discs from the true positions
of the objects detected. `--ros-free 20` adds 20 missions per team whose take-off points are moved by up to 0.5 m.
With the region's 99 % as the only completion rule (the coverage code of e0c3dc0): 3 drones 54.2 s (ratio 1.56),
5 drones 65.8 s (2.03); over the 21 missions 3 drones 53.5 s on average (at most 65.8 s), ratio 1.60, one object
never found in 6 of the 21, 5 drones 60.8 s, 1.89, one missed in 1 of 21 (at the rim of the last follow-up disc).
With the completion over the region's fresh ground too and whole cells beyond the region (control.coverage_search;
2026-12-24 00:26 UTC): 3 drones 56.2 s (1.62; the 6 m region 19.4 s, follow-up discs 3.8, 5.1, 6.0, 7.2 m 9.4,
4.6, 5.0, 17.8 s), 5 drones 65.4 s (2.02); over the 21 missions 3 drones 68.7 s (at most 78.6 s), ratio 1.97,
5 drones 65.2 s (71.4 s), 2.01, every object found in all 42 (and in all 102 of `--ros-free 50`). With the first
region's bands by the drones' anchors (shared with the summaries here every 0.5 s; 2026-12-24 04:04 UTC): 3 drones
56.2 s (1.62), 5 drones 58.8 s (1.82; the 9 m region 27.8 s); over the 51 missions of `--ros-free 50` 67.6 s (1.94)
and 63.2 s (1.96), an object missed in 1 of 102 (5 drones, seed 49). With the follow-up discs' new ground in sectors
by the anchors, lanes only where needed and follow-up discs holding every cell they reach into (cover8,
control.coverage_search; 2026-12-24 07:22 UTC): 3 drones 63.2 s (1.74), 5 drones 59.4 s (1.79); over the 51
missions 63.0 s (1.72, at most 74.6 s) and 59.2 s (1.78, at most 73.4 s), every object found in all 102. As the
drones' controllers do with ROS, the configured circle's 2 m disc is set before the search region (never covered,
so the search region is no follow-up). With follow-up discs at least 6 m wide (--coverage-min-follow-up) and the
1.5 m/s transit speed (2026-12-24 11:00 UTC): 3 drones 59.6 s (1.61), 5 drones 56.8 s (1.70); the ten missions of
`--ros-free 10` per team 56.4 s (at most 59.8 s) and 59.4 s (63.2 s), every object found in all.
"""

import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "src"))

from perception_formation.tools.search_metrics import coverage_bound_s, default_footprint  # noqa: E402

#: run_all.py: no second run beside busy processes (each run loads the machine itself)
LOADED = False
SEEDS = int(os.environ.get("PF_BENCH_SEARCH_SEEDS", "5"))
TEAMS = tuple(int(n) for n in os.environ.get("PF_BENCH_SEARCH_TEAMS", "3 5").split())
SPEED = 0.444
#: [m] --search-radius per team size (see above)
SEARCH_RADIUS_M = {3: 6.0, 5: 9.0}
ROS_PY = "/usr/bin/python3"


def one_mission(n, seed, out):
    """metrics.json of one coverage mission (None when it wrote none)."""
    uavs = ["uav%d" % (i + 1) for i in range(n)]
    argv = ["rosrun", "perception_formation", "mission", "--search", "coverage", "--uavs"] + uavs
    argv += ["--seed", str(seed), "--search-speed", str(SPEED), "--hold", "5", "--out", out, "--rtf", "0"]
    argv += ["--search-radius", str(SEARCH_RADIUS_M.get(n, 6.0))]
    run = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=3600)
    path = os.path.join(out, "metrics.json")
    metrics = None
    if os.path.exists(path):
        with open(path) as handle:
            metrics = json.load(handle)
    if metrics is None or metrics.get("search_duration_s") is None:
        tail = run.stdout.decode("utf-8", "replace").splitlines()[-5:]
        sys.stderr.write("bench_search: n=%d seed=%d without a search phase:\n  %s\n" % (n, seed, "\n  ".join(tail)))
    else:
        sys.stderr.write(
            "bench_search: n=%d seed=%d: search %.1f s, every object detected at %s s, RTF %.2f\n"
            % (
                n,
                seed,
                metrics["search_duration_s"],
                metrics.get("time_to_all_detected_s"),
                metrics.get("achieved_real_time_factor") or 0.0,
            )
        )
        sys.stderr.flush()
    return metrics


def figures_of(n, runs):
    """The figures of one team size from its runs' metrics."""
    swath = 2.0 * default_footprint().half_y
    searches, ratios, found, times = [], [], [], []
    for m in runs:
        if m is None or m.get("search_duration_s") is None:
            continue
        searches.append(m["search_duration_s"])
        bound = coverage_bound_s(m.get("coverage_seen_area_m2"), n, swath, SPEED)
        if bound:
            ratios.append(m["search_duration_s"] / bound)
        found.append(m.get("time_to_all_detected_s") is not None)
        if m.get("time_to_all_detected_s") is not None:
            times.append(m["time_to_all_detected_s"])

    def mean(values):
        return round(sum(values) / len(values), 3) if values else None

    return {
        "runs_n%d" % n: len(runs),
        "search_s_n%d" % n: mean(searches),
        "ratio_to_bound_n%d" % n: mean(ratios),
        "all_found_n%d" % n: mean([1.0 if f else 0.0 for f in found]),
        "time_to_all_detected_s_n%d" % n: mean(times),
    }


def run():
    figures = {"seeds": SEEDS, "speed_m_s": SPEED}
    for n in TEAMS:
        runs = []
        for seed in range(SEEDS):
            with tempfile.TemporaryDirectory(prefix="pf_bench_search_") as out:
                runs.append(one_mission(n, seed, out))
        figures.update(figures_of(n, runs))
    return figures


def ros_free_mission(n, radius=None, seed=None, dt=0.2, limit_s=600.0):
    """{figure: value} of one ROS-free coverage mission of n drones on the default world (see the docstring); with
    a `seed`, the take-off points are moved by up to 0.5 m (uniform in x and y) to vary the missions."""
    import numpy as np

    from perception_formation.control.coverage_search import CoverageSearch
    from perception_formation.sim.world import load_world
    from perception_formation.tools.coverage_follow_up import FollowUpDiscs

    world = load_world(os.path.join(os.path.dirname(HERE), "config", "worlds", "grass_plane_color_boxes.yaml"))
    objects = np.array([o.position[:2] for o, _ in world.detectable_objects()])
    footprint = default_footprint()
    names = ["uav%d" % (k + 1) for k in range(n)]
    pos = {u: np.array(world.spawn_for(k)[:2], dtype=float) for k, u in enumerate(names)}
    if seed is not None:
        rng = np.random.default_rng(seed)
        pos = {u: p + rng.uniform(-0.5, 0.5, 2) for u, p in pos.items()}
    team = {u: CoverageSearch(u, footprint, safety_area=world.safety_area, speed=SPEED) for u in names}
    for u in names:
        team[u].set_team(names)
        team[u].set_region(tuple(np.mean([pos[v] for v in names], axis=0)), 2.0)  # the configured circle's disc
    found, t, t_all, covered, regions = np.zeros(len(objects), dtype=bool), 0.0, None, set(), []
    disc = (tuple(np.mean([pos[u] for u in names], axis=0)), SEARCH_RADIUS_M.get(n, 6.0) if radius is None else radius)
    # the mission's defaults of --coverage-margin and --coverage-min-follow-up, and MAX_FOLLOW_UP_REGIONS
    follow = FollowUpDiscs(2.0, 10, min_radius=6.0)
    half = np.array([footprint.half_x, footprint.half_y]) - 0.3  # coverage/edge_margin
    while disc is not None and t < limit_s:
        for u in names:
            team[u].set_region(*disc)
        covered |= set(map(tuple, team[names[0]].region.cell_indices().tolist()))
        t0, tick = t, 0
        while not all(team[u].complete for u in names) and t < limit_s:
            if tick % int(round(0.5 / dt)) == 0:
                shared = {u: (team[u].map.summary(), team[u].epoch, team[u].anchor) for u in names}
                for u in names:
                    for other, (summary, epoch, anchor) in shared.items():
                        if other != u:
                            team[u].merge(summary)
                            team[u].adopt_epoch(epoch)
                            if anchor is not None:
                                team[u].set_anchor(other, *anchor)
            for u in names:
                team[u].mark((pos[u][0], pos[u][1], footprint.height), 0.0)
                step = team[u].goal(pos[u], dt) - pos[u]
                dist = float(np.linalg.norm(step))
                if dist > 0:
                    pos[u] = pos[u] + step * min(1.0, dt / dist)
                found |= np.all(np.abs(objects - pos[u]) <= half, axis=1)
            t, tick = t + dt, tick + 1
            if t_all is None and found.all():
                t_all = t
        regions.append((round(disc[1], 2), round(t - t0, 1)))
        known = objects[found]
        centre = known.mean(axis=0) if len(known) else None
        spread = float(np.max(np.linalg.norm(known - centre, axis=1))) if len(known) else 0.0
        disc = follow.update(centre, spread, len(known)) if len(known) else None
    area = len(covered) * team[names[0]].cell ** 2
    bound = coverage_bound_s(area, n, 2.0 * footprint.half_y, SPEED)
    return {
        "drones": n,
        "search_s": round(t, 1),
        "ratio_to_bound": round(t / bound, 2),
        "found": "%d/%d" % (int(found.sum()), len(objects)),
        "time_to_all_detected_s": None if t_all is None else round(t_all, 1),
        "regions_radius_s": regions,
    }


if __name__ == "__main__":
    if sys.argv[1:2] == ["--ros-free"]:
        for n in TEAMS:
            print(ros_free_mission(n))
            for seed in range(int(sys.argv[2]) if len(sys.argv) > 2 else 0):
                print("  seed %d" % seed, ros_free_mission(n, seed=seed))
        sys.exit(0)
    for key, value in run().items():
        print("%-28s %s" % (key, value))
