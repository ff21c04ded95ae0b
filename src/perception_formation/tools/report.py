"""Mission report from a rosbag alone: `report BAG OUT [--safety-distance X]` writes report.md, PNGs, metrics.json.

The bag holds the drones' odometry, detections, fused estimates, goals, motion states, claims and references, the
stub simulator's ground truth and the mission runner's JSON events (`/mission/events`). `bag` reads it into plain
lists, `analysis` computes the metrics (formulas in `metrics`), `figures` draws the thesis' figures (Fig. 5.5-5.8)
plus the ground-truth ones, and `markdown` writes report.md with the covariance tables (Tables 5.1-5.4).
"""

import argparse
import json
import math
import os
import sys

import numpy as np

from perception_formation.tools.analysis import DEFAULT_SAFETY_DISTANCE, Analysis
from perception_formation.tools.bag import ODOMETRY_TOPICS, read_bag
from perception_formation.tools.figures import draw_figures
from perception_formation.tools.markdown import write_markdown


def generate(bag_path, out, safety_distance=None):
    """Read the bag, write report.md, the PNGs and metrics.json into `out`; returns the metrics dict."""
    data = read_bag(bag_path)
    if not any(r.odom_t for r in data.drones.values()):
        raise ValueError("bag %s has no drone odometry (/<uav>/%s)" % (bag_path, " or ".join(ODOMETRY_TOPICS.values())))
    os.makedirs(out, exist_ok=True)
    a = Analysis(data, safety_distance)
    figs = draw_figures(a, out)
    a.m["figures"] = sorted(figs.values())
    metrics_json = json_clean(a.m)
    with open(os.path.join(out, "metrics.json"), "w") as f:
        json.dump(metrics_json, f, indent=2, sort_keys=True)
    write_markdown(a, figs, out)
    return metrics_json


def json_clean(v):
    """Plain JSON values: numpy scalars as Python ones, NaN and infinities as null."""
    if isinstance(v, dict):
        return {str(k): json_clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [json_clean(x) for x in v]
    if isinstance(v, (np.floating, float)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag", help="rosbag of a mission")
    parser.add_argument("out", help="output folder (created)")
    parser.add_argument(
        "--safety-distance",
        type=float,
        default=None,
        help="[m] line in the pairwise figure (default: start event, else %.1f)" % DEFAULT_SAFETY_DISTANCE,
    )
    args = parser.parse_args(argv)
    from rosbag import ROSBagException

    try:
        generate(args.bag, args.out, args.safety_distance)
    except (OSError, ValueError, ROSBagException) as err:
        print("report: %s" % err, file=sys.stderr)
        return 1
    print("report: %s" % os.path.join(args.out, "report.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
