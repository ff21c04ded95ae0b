"""What the keyboard commander sends: one key + the current states of all drones -> explicit commands.

The key map is the one of the original code (V2 ModeCommanderNode.cpp), not thesis Table 4.1, which has `a`/`d`
reversed: in the code (and here) `a` = centre y +1 m and `d` = centre y -1 m (ENU: `a` moves the circle left).

The original sent a Trigger TOGGLE to every drone, so one failed call left the drones in different modes and two
commanders cancelled each other out. Here every key is turned into EXPLICIT values computed once from the states
of all drones, and the same value is set on every drone (SetMode/SetFlag/SetSearchCircle are idempotent):

- `m` (mode), `i` (ignore), `r` (record centroid), `c` (automatic search): if all answering drones agree, the target
  is the opposite of their common value (the original toggle). If they disagree, the key converges them to a
  fixed value instead: mode -> form_formation (the drones still searching join the formation), ignore -> on (the
  original's warning: ignore on when returning to searching), record -> off and automatic -> off (the circle
  stops moving; the original's warning: recording off before motion on).
- `1`..`8`: toggle motion of the k-th drone of `uav_names` (the original had 1/2/3 for its three drones). `9` and
  `0` keep their original meaning (radius -1 / +1 m), so only the first eight drones have a motion key; further
  drones are switched with the non-interactive form (`--set motion=on --uav uavN`).
- `0`/`9` (radius +/-1 m), `w`/`s` (centre x +/-1 m), `a`/`d` (centre y +/-1 m): the new value is the reference
  drone's value plus the step, set on every drone; the reference drone is the own drone if it is in `uav_names`
  and answered, else the first answering drone of `uav_names`. So pressing `0` with radii 3 and 4 gives 4 (own = 3)
  on every drone, not 4 and 5. The MotionOptimizer refuses radii outside its limits and the refusal is reported.
- `q`: stop this drone's nodes (handled by the caller; no drone command).
Upper case works for the letter keys as in the original, except `Q` (the original stopped on `q` only).
"""

import collections
import math

from perception_formation.control.motion_modes import FLAGS, FORM_FORMATION, MODE_NAMES, SEARCHING

#: radius/centre step [m] of the original (increase_radius, trigger_increase_x, ...)
STEP = 1.0
#: number of drones that have a motion key (1..8; 9 and 0 are the radius keys)
MOTION_KEYS = 8

# One drone's state as the commander sees it (from MotionState). mode: SEARCHING/FORM_FORMATION; center: (x, y);
# coverage: share of the search region seen in coverage search mode, NaN in circle mode.
#: why: what keeps the drone from flying, from its MotionState (motion_off_reason, else hold_reason; '' = nothing)
DroneState = collections.namedtuple(
    "DroneState", "mode motion ignore record automatic radius center slot coverage why", defaults=(math.nan, "")
)

# One explicit command to one drone. kind "mode": value = SEARCHING/FORM_FORMATION; kind "flag": field = one of
# FLAGS, value = bool; kind "radius": value = float [m]; kind "center": value = (x, y) [m].
Command = collections.namedtuple("Command", "uav kind field value")

# What a key means: commands to send, stop_own = stop this drone's nodes, error = why nothing can be sent.
KeyAction = collections.namedtuple("KeyAction", "commands stop_own error description")

#: the key map (lower case), in the order of the guide
KEY_HELP = (
    ("1..8", "motion on/off of drone 1..8 of uav_names"),
    ("m", "mode searching <-> form_formation (all drones)"),
    ("i", "ignore own detections while searching (all)"),
    ("r", "record circle centre = drones' centroid (all)"),
    ("c", "automatic search, circle advances (all)"),
    ("0 / 9", "search radius +1 / -1 m (all)"),
    ("w / s", "search centre x +1 / -1 m (all)"),
    ("a / d", "search centre y +1 / -1 m (all; thesis: d/a)"),
    ("q", "stop this drone's nodes"),
    ("space/Enter", "refresh the table"),
)

_FLAG_KEYS = {"i": "ignore", "r": "record", "c": "automatic"}
# value a flag converges to when the drones disagree (see module docstring)
_FLAG_ON_DISAGREEMENT = {"motion": False, "ignore": True, "record": False, "automatic": False}
_CIRCLE_KEYS = {
    "0": ("radius", STEP),
    "9": ("radius", -STEP),
    "w": ("center", (STEP, 0.0)),
    "s": ("center", (-STEP, 0.0)),
    "a": ("center", (0.0, STEP)),
    "d": ("center", (0.0, -STEP)),
}
_REFRESH_KEYS = (" ", "\n", "\r")


def _known(uav_names, states):
    return [(uav, states[uav]) for uav in uav_names if states.get(uav) is not None]


def _nothing(error="", description=""):
    return KeyAction([], False, error, description)


def _reference(uav_names, states, own):
    """The drone whose radius/centre a relative step starts from (own if it answered, else the first answering)."""
    if own in uav_names and states.get(own) is not None:
        return own, states[own]
    known = _known(uav_names, states)
    return known[0] if known else (None, None)


def is_key(key):
    """True for the keys of the map (letter keys in either case except Q)."""
    if key in _REFRESH_KEYS or key == "q":
        return True
    if len(key) != 1:
        return False
    lower = key.lower()
    return lower in "mircwsad" or (key.isdigit() and (key in "09" or 1 <= int(key) <= MOTION_KEYS))


def converge_mode(values):
    """Target mode from the drones' current modes: the opposite when all agree, form_formation when they differ."""
    values = set(values)
    if len(values) == 1:
        return SEARCHING if values.pop() == FORM_FORMATION else FORM_FORMATION
    return FORM_FORMATION


def converge_flag(flag, values):
    """Target value of a flag: the opposite when all agree, the flag's convergence value when they differ."""
    values = set(values)
    if len(values) == 1:
        return not values.pop()
    return _FLAG_ON_DISAGREEMENT[flag]


def commands_for_key(key, uav_names, states, own=None):
    """The explicit commands for one key.

    uav_names: the drones in commander order; states: uav -> DroneState, or None when the drone did not answer;
    own: this commander's drone (reference for relative steps, target of `q`). Commands go to EVERY drone of
    uav_names (also to those that did not answer, so a drone that comes back gets the same value), except the
    motion keys, which address one drone.
    """
    if not uav_names:
        return _nothing("uav_names is empty")
    if key in _REFRESH_KEYS:
        return _nothing(description="refresh")
    if key == "q":
        return KeyAction([], True, "", "stop the nodes of %s" % own)
    if not is_key(key):
        return _nothing("unknown key %r" % key)
    lower = key.lower()
    known = _known(uav_names, states)

    if key.isdigit() and key not in "09":
        index = int(key) - 1
        if index >= len(uav_names):
            return _nothing("key %s: there is no drone %s (uav_names has %d)" % (key, key, len(uav_names)))
        uav = uav_names[index]
        if states.get(uav) is None:
            return _nothing("key %s: state of %s unknown (no answer), not toggling blindly" % (key, uav))
        value = not states[uav].motion
        return KeyAction([Command(uav, "flag", "motion", value)], False, "", "%s motion %s" % (uav, _on(value)))

    if not known:
        return _nothing("key %s: no drone answered, cannot compute the target" % key)
    if lower == "m":
        mode = converge_mode(state.mode for _, state in known)
        return KeyAction(
            [Command(uav, "mode", "mode", mode) for uav in uav_names], False, "", "mode %s" % MODE_NAMES[mode]
        )
    if lower in _FLAG_KEYS:
        flag = _FLAG_KEYS[lower]
        value = converge_flag(flag, [getattr(state, flag) for _, state in known])
        return KeyAction(
            [Command(uav, "flag", flag, value) for uav in uav_names], False, "", "%s %s" % (flag, _on(value))
        )
    kind, step = _CIRCLE_KEYS[lower]
    ref_uav, ref = _reference(uav_names, states, own)
    if kind == "radius":
        value = ref.radius + step
        description = "radius %.1f m (from %s)" % (value, ref_uav)
    else:
        value = (ref.center[0] + step[0], ref.center[1] + step[1])
        description = "centre (%.1f, %.1f) m (from %s)" % (value[0], value[1], ref_uav)
    return KeyAction([Command(uav, kind, kind, value) for uav in uav_names], False, "", description)


_BOOL_WORDS = {"on": True, "true": True, "1": True, "yes": True, "off": False, "false": False, "0": False, "no": False}
_MODE_WORDS = {
    "searching": SEARCHING,
    "search": SEARCHING,
    "form_formation": FORM_FORMATION,
    "formation": FORM_FORMATION,
}
SETTINGS = ("mode", "radius", "center") + FLAGS


def parse_setting(text):
    """`name=value` of the non-interactive form -> (kind, field, value); raises ValueError naming what is wrong.

    mode=searching|form_formation, motion|ignore|record|automatic=on|off, radius=<m>, center=<x>,<y>.
    """
    if "=" not in text:
        raise ValueError("setting %r must be name=value, name one of %s" % (text, ", ".join(SETTINGS)))
    name, raw = (part.strip() for part in text.split("=", 1))
    name, word = name.lower(), raw.lower()
    if name == "mode":
        if word not in _MODE_WORDS:
            raise ValueError("mode must be searching or form_formation, got %r" % raw)
        return "mode", "mode", _MODE_WORDS[word]
    if name in FLAGS:
        if word not in _BOOL_WORDS:
            raise ValueError("%s must be on or off, got %r" % (name, raw))
        return "flag", name, _BOOL_WORDS[word]
    if name == "radius":
        value = _finite(raw, name)
        if value <= 0:
            raise ValueError("radius must be > 0, got %r" % raw)
        return "radius", "radius", value
    if name == "center":
        parts = raw.split(",")
        if len(parts) != 2:
            raise ValueError("center must be x,y, got %r" % raw)
        return "center", "center", (_finite(parts[0], "center x"), _finite(parts[1], "center y"))
    raise ValueError("unknown setting %r, expected one of %s" % (name, ", ".join(SETTINGS)))


def commands_for_setting(text, uav_names):
    """The commands of one `--set name=value`: the same explicit value on every drone of uav_names."""
    kind, field, value = parse_setting(text)
    return [Command(uav, kind, field, value) for uav in uav_names]


def _finite(raw, name):
    try:
        value = float(raw)
    except ValueError:
        raise ValueError("%s must be a number, got %r" % (name, raw)) from None
    if not math.isfinite(value):
        raise ValueError("%s must be finite, got %r" % (name, raw))
    return value


def _on(value):
    return "on" if value else "off"


# -- the state table printed after every key -----------------------------------------------------------------------
_COLUMNS = (
    ("mode", lambda s: _SHORT_MODES.get(s.mode, "?%s" % s.mode)),
    ("motion", lambda s: _on(s.motion)),
    ("ignore", lambda s: _on(s.ignore)),
    ("rec", lambda s: _on(s.record)),
    ("auto", lambda s: _on(s.automatic)),
    ("radius", lambda s: "%.2f" % s.radius),
    ("centre", lambda s: "(%.2f, %.2f)" % (s.center[0], s.center[1])),
    ("slot", lambda s: "%d" % s.slot),
    ("cov", lambda s: "%d%%" % math.floor(100.0 * s.coverage) if math.isfinite(s.coverage) else "-"),
)
_SHORT_MODES = {SEARCHING: "searching", FORM_FORMATION: "formation"}
# columns expected to be equal on every drone (motion is per drone, slots differ by design)
_SHARED_COLUMNS = ("mode", "ignore", "rec", "auto", "radius", "centre")


def diverging_columns(uav_names, states):
    """Names of the shared columns in which the answering drones differ."""
    known = _known(uav_names, states)
    out = []
    for name, cell in _COLUMNS:
        if name in _SHARED_COLUMNS and len({cell(state) for _, state in known}) > 1:
            out.append(name)
    return out


def format_state_table(uav_names, states, own=None, notes=None):
    """A compact table (< 80 columns), one row per drone, the own one marked `>`; a differing shared column is marked
    `*` in the header and in the rows.

    notes: uav -> short text appended to the row (e.g. the answer of a refused command); without one, the drone's
    own `why` (what keeps it from flying) is appended.
    """
    notes = notes or {}
    diverging = set(diverging_columns(uav_names, states))
    header = ["  uav"] + [name + ("*" if name in diverging else "") for name, _ in _COLUMNS]
    rows = []
    for uav in uav_names:
        label = ("> " if uav == own else "  ") + uav
        state = states.get(uav)
        if state is None:
            rows.append([label, "no answer"] + [""] * (len(_COLUMNS) - 1))
        else:
            rows.append([label] + [cell(state) + ("*" if name in diverging else "") for name, cell in _COLUMNS])
    widths = [max(len(row[i]) for row in [header] + rows) for i in range(len(header))]
    lines = ["  ".join(text.ljust(width) for text, width in zip(header, widths)).rstrip()]
    for uav, row in zip(uav_names, rows):
        line = "  ".join(text.ljust(width) for text, width in zip(row, widths)).rstrip()
        note = notes.get(uav) or (states[uav].why if states.get(uav) is not None else "")
        if note:
            line += "  <- " + note
        lines.append(line)
    if diverging:
        lines.append("* drones differ in: " + ", ".join(sorted(diverging)))
    return "\n".join(lines)
