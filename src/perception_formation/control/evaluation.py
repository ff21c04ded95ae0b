"""Closed-loop comparison of the optimiser variants: the controller flying the simulator's MRS-like flight model.

`python3 -m perception_formation.control.evaluation [--figure PATH]` prints the table of docs/control.md and draws
the distance-against-time figure. Each drone runs a FormationController (the one the MotionOptimizer nodelet runs)
at 5 Hz; its reference goes to a sim.flight.Multirotor, the stub simulator's model of the MRS MpcTracker under the
`medium` constraints (2 m/s, 2 m/s^2), integrated at 100 Hz. Odometry is the body's position at the tick;
neighbours' claims are the positions they published at their previous tick (one tick old, as over the network).
Perception is perfect: the goal is the true centroid of the default world's detectable objects.

Scenarios:
- `step`: one drone, hovering, its slot 10 m away.
- `forming`: three drones of the default mission at its search end: searching on the 4 m lap around the centroid
  (virtual point at the mission's 0.444 m/s), switched to form formation at 4 moments evenly spread over the lap;
  the goal is the mission's (centroid (6.0, 5.7), formation radius 4 m).

Metrics per run, from the form-formation command: time until every drone is within 0.5 m of its slot (the
mission's criterion), peak horizontal speed, overshoot (largest distance past the slot along the approach
direction), formation RMS error (distance to the slots over the 20 s after the slots were reached, the mission's
hold), and the minimum distance between two drones over the whole run.
"""

import argparse
import math

import numpy as np

from perception_formation.control import motion_modes
from perception_formation.control.cost import ORIGINAL_WEIGHTS, CostWeights
from perception_formation.control.formation_controller import FormationController, FormationTarget, Neighbour
from perception_formation.control.optimizer import FormationOptimizer
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.control.search_circle import SearchCircle
from perception_formation.safety_area import SafetyArea
from perception_formation.sim.flight import CONSTRAINTS, FLYING, Multirotor

CONTROL_DT = 0.2  # [s] the MotionOptimizer's 5 Hz tick
PHYSICS_DT = 0.01  # [s] flight model step
HEIGHT = 5.0  # [m] formation height
SLOT_TOLERANCE = 0.5  # [m] the mission's "in its slot"
HOLD = 20.0  # [s] the mission's hold, the window of the formation RMS error
#: the default mission: world grass_plane_color_boxes, its detectable objects' centroid and the formation radius
#: SensFuse derives (max(4, 0.5 x spread 5.2 m)); the final search laps have radius 4 m around the centroid.
MISSION_CENTROID = (6.0, 5.7, 0.0)
MISSION_RADIUS = 4.0
MISSION_SEARCH_SPEED = 0.444
LAP_RADIUS = 4.0
TEAM = ("uav1", "uav2", "uav3")
#: the parameters the MotionOptimizer takes by default (config/default.yaml)
SAFETY_DISTANCE, MAX_STEP = 1.5, 3.0
AREA = SafetyArea([(-30.0, -30.0), (30.0, -30.0), (30.0, 30.0), (-30.0, 30.0)], 0.5, 10.0)


class Run:
    """One closed-loop flight: time series of positions, velocities and slots (from the formation command)."""

    def __init__(self, names):
        self.names = list(names)
        self.t, self.position, self.speed, self.slot = [], [], [], []
        self.start = None  # positions at the formation command
        self.min_separation = float("inf")

    def distances(self):
        """(T x N) distance of every drone to its slot."""
        return np.linalg.norm(np.array(self.position) - np.array(self.slot), axis=2)

    def metrics(self):
        t, d = np.array(self.t), self.distances()
        inside = np.all(d <= SLOT_TOLERANCE, axis=1)
        reached = int(np.argmax(inside)) if inside.any() else None
        final_slot = np.array(self.slot[-1])
        approach = final_slot - self.start
        norms = np.linalg.norm(approach, axis=1, keepdims=True)
        u = approach / np.where(norms > 1e-9, norms, 1.0)
        past = np.einsum("tnk,nk->tn", np.array(self.position) - final_slot[None], u)
        out = {
            "time_to_slot_s": float(t[reached]) if reached is not None else float("nan"),
            "peak_speed_mps": float(np.max(self.speed)),
            "overshoot_m": float(max(0.0, np.max(past))),
            "formation_rms_m": float("nan"),
            "min_separation_m": self.min_separation,
        }
        if reached is not None:
            window = (t >= t[reached]) & (t <= t[reached] + HOLD)
            out["formation_rms_m"] = float(np.sqrt(np.mean(np.square(d[window]))))
        return out


#: what is compared: (label, optimiser variant, cost weights (None = the defaults))
CONFIGS = (
    ("legacy_v2", "legacy_v2", None),
    ("irprop_plus", "irprop_plus", None),
    ("irprop_plus, smoothness 8", "irprop_plus", ORIGINAL_WEIGHTS),
)


def make_controller(name, names, variant, weights=None):
    """A FormationController with the MotionOptimizer's defaults, the given optimiser variant and cost weights
    (a dict like cost.DEFAULT_WEIGHTS; None = the defaults)."""
    ctrl = FormationController(
        name,
        list(names),
        FormationOptimizer(variant=variant, weights=None if weights is None else CostWeights(**weights)),
        SafetyFilter(AREA, SAFETY_DISTANCE, MAX_STEP),
        search_circle=SearchCircle(MISSION_SEARCH_SPEED),
        formation_height=HEIGHT,
    )
    ctrl.modes.set_flag("motion", True)
    return ctrl


def fly(variant, starts, goal, search_time=0.0, duration=40.0, search_center=None, weights=None):
    """Fly the team from hovering at `starts` {name: (x, y)}: searching for `search_time` s (automatic, on the
    LAP_RADIUS circle around `search_center`), then form formation around `goal` (FormationTarget) for `duration` s.
    Returns the Run (recorded from the formation command)."""
    names = sorted(starts)
    ctrls = {n: make_controller(n, names, variant, weights) for n in names}
    bodies = {}
    for n in names:
        body = Multirotor((starts[n][0], starts[n][1], HEIGHT), CONSTRAINTS["medium"])
        body.state = FLYING
        bodies[n] = body
    if search_time > 0:
        for c in ctrls.values():
            c.modes.set_search_circle(LAP_RADIUS, search_center)
            c.modes.set_flag("automatic", True)
    claims = {n: Neighbour(n, starts[n]) for n in names}
    run = Run(names)
    steps_per_tick = int(round(CONTROL_DT / PHYSICS_DT))
    total_ticks = int(round((search_time + duration) / CONTROL_DT))
    formation_tick = int(round(search_time / CONTROL_DT))
    for tick in range(total_ticks):
        if tick == formation_tick:
            for c in ctrls.values():
                c.modes.set_mode(motion_modes.FORM_FORMATION)
            run.start = np.array([bodies[n].position[:2] for n in names])
        forming = tick >= formation_tick
        new_claims = {}
        slots = []
        for n in names:
            own = bodies[n].position.copy()
            neighbours = [claims[o] for o in names if o != n]
            for nb in neighbours:
                nb.age = CONTROL_DT
            res = ctrls[n].tick(own, neighbours, goal if forming else None, [], CONTROL_DT)
            new_claims[n] = Neighbour(n, own[:2], res.slot_index, ctrls[n].search_phase, 0.0)
            if res.reference is not None:
                bodies[n].set_reference(res.reference, res.heading)
            slots.append(res.slot_position[:2] if res.slot_position is not None else own[:2])
        claims = new_claims
        for k in range(steps_per_tick):
            for body in bodies.values():
                body.step(PHYSICS_DT)
            pos = np.array([bodies[n].position[:2] for n in names])
            if len(names) > 1:
                gaps = [np.linalg.norm(pos[i] - pos[j]) for i in range(len(names)) for j in range(i)]
                run.min_separation = min(run.min_separation, min(gaps))
            if forming:
                run.t.append((tick - formation_tick) * CONTROL_DT + (k + 1) * PHYSICS_DT)
                run.position.append(pos)
                run.speed.append(max(np.linalg.norm(bodies[n].velocity[:2]) for n in names))
                run.slot.append(np.array(slots))
    return run


def step_scenario(variant, distance=10.0, duration=30.0, weights=None):
    """One drone hovering `distance` m from its slot (slot 0 of a one-drone formation, east of the start)."""
    goal = FormationTarget((distance - MISSION_RADIUS, 0.0, 0.0), MISSION_RADIUS)
    return fly(variant, {"uav1": (0.0, 0.0)}, goal, duration=duration, weights=weights)


def forming_starts():
    """The three drones in their search slots at phase 0 of the lap around the mission's centroid."""
    virtual = np.array(MISSION_CENTROID[:2]) + (LAP_RADIUS, 0.0)
    angles = 2.0 * math.pi * np.arange(3) / 3.0
    return {n: virtual + LAP_RADIUS * np.array([math.cos(a), math.sin(a)]) for n, a in zip(TEAM, angles)}


def forming_scenario(variant, switch_fraction, duration=40.0, settle=10.0, weights=None):
    """The default mission's search end: `settle` s of searching to reach the lap's steady state, then a further
    `switch_fraction` of the lap, then form formation."""
    lap = 2.0 * math.pi * LAP_RADIUS / MISSION_SEARCH_SPEED
    goal = FormationTarget(MISSION_CENTROID, MISSION_RADIUS)
    return fly(
        variant,
        forming_starts(),
        goal,
        search_time=settle + switch_fraction * lap,
        duration=duration,
        search_center=MISSION_CENTROID[:2],
        weights=weights,
    )


def summarise(runs):
    """Mean and worst of each metric over runs (worst = max, except min_separation: min)."""
    ms = [r.metrics() for r in runs]
    out = {}
    for key in ms[0]:
        values = np.array([m[key] for m in ms])
        out[key] = float(np.mean(values))
        out[key + "_worst"] = float(np.min(values) if key == "min_separation_m" else np.max(values))
    return out


def evaluate(switches=4, duration=30.0):
    """{label: {"step": metrics, "forming": summarised metrics}} for every CONFIGS entry, and the runs behind them
    (for the figure)."""
    results, runs = {}, {}
    for label, variant, weights in CONFIGS:
        step = step_scenario(variant, duration=duration, weights=weights)
        forming = [forming_scenario(variant, k / switches, duration, weights=weights) for k in range(switches)]
        results[label] = {"step": step.metrics(), "forming": summarise(forming)}
        runs[label] = (step, forming)
    return results, runs


def figure(runs, path):
    """Distance to the slot against time for both variants: the step and the worst drone of the forming runs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    colours = {"irprop_plus": "tab:blue", "legacy_v2": "tab:red", "irprop_plus, smoothness 8": "tab:grey"}
    for variant, (step, forming) in sorted(runs.items()):
        axes[0].plot(step.t, step.distances()[:, 0], color=colours.get(variant), label=variant)
        for k, run in enumerate(forming):
            axes[1].plot(
                run.t,
                run.distances().max(axis=1),
                color=colours.get(variant),
                alpha=0.6,
                label=variant if k == 0 else None,
            )
    axes[0].set_title("one drone, slot 10 m away")
    axes[1].set_title("3 drones from the mission's search end (4 phases)")
    for ax in axes:
        ax.axhline(SLOT_TOLERANCE, color="grey", linestyle=":", linewidth=1)
        ax.set_xlabel("time since the form-formation command [s]")
        ax.set_xlim(0, 15)
        ax.grid(True, alpha=0.3)
        ax.legend()
    axes[0].set_ylabel("distance to the slot [m] (right: worst drone)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


ROWS = (
    ("time_to_slot_s", "time to within 0.5 m [s]", "%.2f"),
    ("peak_speed_mps", "peak speed [m/s]", "%.2f"),
    ("overshoot_m", "overshoot [m]", "%.2f"),
    ("formation_rms_m", "formation RMS (20 s) [m]", "%.3f"),
    ("min_separation_m", "min separation [m]", "%.2f"),
)


def table(results):
    """The Markdown table of docs/control.md: one row per configuration and scenario."""
    head = "| optimiser | scenario | " + " | ".join(label for _, label, _ in ROWS) + " |"
    lines = [head, "|---" * (2 + len(ROWS)) + "|"]
    for label, _, _ in CONFIGS:
        step, forming = results[label]["step"], results[label]["forming"]
        cells = ["-" if key == "min_separation_m" else fmt % step[key] for key, _, fmt in ROWS]
        lines.append("| %s | step 10 m | %s |" % (label, " | ".join(cells)))
        cells = [(fmt + " (" + fmt + ")") % (forming[key], forming[key + "_worst"]) for key, _, fmt in ROWS]
        lines.append("| %s | forming, mean (worst) of 4 | %s |" % (label, " | ".join(cells)))
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--figure", help="write the distance-against-time figure (PNG) here")
    args = parser.parse_args(argv)
    results, runs = evaluate()
    print(table(results))
    if args.figure:
        figure(runs, args.figure)
        print("figure: %s" % args.figure)


if __name__ == "__main__":
    main()
