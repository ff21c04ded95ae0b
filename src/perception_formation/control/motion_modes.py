"""The explicit motion state of one drone and the commands that change it (thesis Table 4.1).

Every command exists in two forms: an explicit setter (idempotent, what SetMode/SetFlag/SetSearchCircle call) and
the original's toggle or +/-1 m step (what the std_srvs/Trigger services and the keyboard commander call). Each
returns (success, message); a refused command leaves the state unchanged. Initial state as in the original:
searching, motion off, ignore on, recording off, automatic off, circle centre (0, 0), radius 2 m.
"""

import math

import numpy as np

SEARCHING = 0
FORM_FORMATION = 1
MODE_NAMES = {SEARCHING: "searching", FORM_FORMATION: "form_formation"}
FLAGS = ("motion", "ignore", "record", "automatic")


class MotionModes:
    """Mode, flags and searching circle of one drone's MotionOptimizer."""

    def __init__(self, search_radius=2.0, min_radius=1.0, max_radius=20.0, search_center=(0.0, 0.0), step=1.0):
        if not (math.isfinite(min_radius) and math.isfinite(max_radius) and 0 < min_radius <= max_radius):
            raise ValueError("need 0 < min_radius <= max_radius, got %r, %r" % (min_radius, max_radius))
        if not (math.isfinite(search_radius) and min_radius <= search_radius <= max_radius):
            raise ValueError("search_radius %r outside [%r, %r]" % (search_radius, min_radius, max_radius))
        if not (math.isfinite(step) and step > 0):
            raise ValueError("step must be finite and > 0, got %r" % (step,))
        self.min_radius, self.max_radius, self.step = float(min_radius), float(max_radius), float(step)
        self.mode = SEARCHING
        self.flags = {"motion": False, "ignore": True, "record": False, "automatic": False}
        self.search_center = np.array(search_center, dtype=float).reshape(2)
        self.search_radius = float(search_radius)

    # -- reading ---------------------------------------------------------------------------------------------
    @property
    def motion_enabled(self):
        return self.flags["motion"]

    @property
    def ignore_detections(self):
        return self.flags["ignore"]

    @property
    def recording(self):
        return self.flags["record"]

    @property
    def automatic(self):
        return self.flags["automatic"]

    def key(self):
        """A value that changes whenever the state does (to publish on change)."""
        return (
            self.mode,
            tuple(sorted(self.flags.items())),
            tuple(np.round(self.search_center, 9)),
            round(self.search_radius, 9),
        )

    def describe(self):
        """One line with the whole state (Trigger responses, logs)."""
        on = {True: "on", False: "off"}
        return "mode=%s motion=%s ignore=%s record=%s automatic=%s center=(%.2f, %.2f) radius=%.2f" % (
            MODE_NAMES[self.mode],
            on[self.flags["motion"]],
            on[self.flags["ignore"]],
            on[self.flags["record"]],
            on[self.flags["automatic"]],
            self.search_center[0],
            self.search_center[1],
            self.search_radius,
        )

    # -- explicit commands -----------------------------------------------------------------------------------
    def set_mode(self, mode):
        if mode not in MODE_NAMES:
            return False, "unknown mode %r" % (mode,)
        self.mode = mode
        return True, "mode set to %s" % MODE_NAMES[mode]

    def set_flag(self, flag, value):
        if flag not in self.flags:
            return False, "unknown flag %r (known: %s)" % (flag, ", ".join(FLAGS))
        self.flags[flag] = bool(value)
        return True, "%s set to %s" % (flag, "on" if value else "off")

    def set_search_circle(self, radius=None, center=None):
        """Set radius and/or centre; the whole call is refused if one part is invalid."""
        if radius is not None and not (math.isfinite(radius) and self.min_radius <= radius <= self.max_radius):
            return False, "radius %r refused: outside [%g, %g]" % (radius, self.min_radius, self.max_radius)
        if center is not None:
            c = np.asarray(center, dtype=float).reshape(-1)[:2]
            if not np.all(np.isfinite(c)):
                return False, "centre %r refused: not finite" % (center,)
            self.search_center = c.copy()
        if radius is not None:
            self.search_radius = float(radius)
        return True, "search circle centre (%.2f, %.2f) radius %.2f" % (
            self.search_center[0],
            self.search_center[1],
            self.search_radius,
        )

    # -- the original's toggles and steps -------------------------------------------------------------------
    def toggle_mode(self):
        return self.set_mode(FORM_FORMATION if self.mode == SEARCHING else SEARCHING)

    def toggle_flag(self, flag):
        if flag not in self.flags:
            return False, "unknown flag %r" % (flag,)
        return self.set_flag(flag, not self.flags[flag])

    def change_radius(self, sign):
        """Radius +/- one step (the original's keys 0 and 9), refused when it would leave [min, max]."""
        return self.set_search_circle(radius=self.search_radius + math.copysign(self.step, sign))

    def move_center(self, dx, dy):
        """Move the circle centre by (dx, dy) steps (the original's w/s/a/d keys: +-1 m in x or y)."""
        return self.set_search_circle(center=self.search_center + self.step * np.array([dx, dy], dtype=float))

    def record_centroid(self, positions):
        """While recording: circle centre := mean of the drones' positions (own and fresh neighbours)."""
        pts = np.asarray(positions, dtype=float).reshape(-1, 2)
        if not self.recording or pts.shape[0] == 0:
            return False
        self.search_center = pts.mean(axis=0)
        return True
