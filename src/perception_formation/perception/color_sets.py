"""HSV colour classes and the named colour sets BlobDet searches for.

The default table is the original BlobDet's (OpenCV HSV scale: H 0-180, S and V 0-255, bounds inclusive). A colour
is one or more HSV bands OR-ed together (red needs two: hue wraps around 0/180). A colour set names the colours
searched in one environment: `ground` = red, blue, purple and `water` = red, purple, orange, as in the original.
Both are plain dicts so that they can come from YAML (`config/colors.yaml`); every loader error names the bad key.
"""

import collections

#: the original's HSV table; `draw_bgr` is the colour its debug image used for that mask
DEFAULT_COLORS = {
    "red": {
        "bands": [
            {"h": [0, 10], "s": [50, 255], "v": [200, 255]},
            {"h": [170, 180], "s": [50, 255], "v": [200, 255]},
        ],
        "draw_bgr": [0, 0, 255],
    },
    "blue": {"bands": [{"h": [75, 130], "s": [75, 255], "v": [177, 255]}], "draw_bgr": [255, 100, 0]},
    "orange": {"bands": [{"h": [15, 25], "s": [75, 255], "v": [177, 255]}], "draw_bgr": [13, 143, 255]},
    "yellow": {"bands": [{"h": [25, 35], "s": [100, 255], "v": [177, 255]}], "draw_bgr": [0, 255, 255]},
    "green": {"bands": [{"h": [35, 75], "s": [100, 255], "v": [177, 255]}], "draw_bgr": [0, 255, 0]},
    "purple": {"bands": [{"h": [140, 170], "s": [50, 255], "v": [200, 255]}], "draw_bgr": [255, 0, 255]},
}

#: the original's `environment` switch
DEFAULT_COLOR_SETS = {
    "ground": ["red", "blue", "purple"],
    "water": ["red", "purple", "orange"],
}

_CHANNEL_LIMITS = (("h", 180), ("s", 255), ("v", 255))

#: one inclusive HSV box: lower = (h, s, v), upper = (h, s, v)
HSVBand = collections.namedtuple("HSVBand", ["lower", "upper"])


class ColorClass:
    """A named colour: the union of its HSV bands, and the BGR colour it is drawn with."""

    def __init__(self, name, bands, draw_bgr=(255, 255, 255)):
        if not bands:
            raise ValueError("colour %r needs at least one HSV band" % name)
        self.name = name
        self.bands = tuple(bands)
        self.draw_bgr = tuple(int(c) for c in draw_bgr)

    def __repr__(self):
        return "ColorClass(%r, %r)" % (self.name, self.bands)


def _int_pair(value, key, limit):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError("%s must be a list [low, high], got %r" % (key, value))
    lo, hi = value
    for bound in (lo, hi):
        if isinstance(bound, bool) or not isinstance(bound, int):
            raise ValueError("%s bounds must be integers, got %r" % (key, value))
    if not (0 <= lo <= hi <= limit):
        raise ValueError("%s must satisfy 0 <= low <= high <= %d, got %r" % (key, limit, value))
    return lo, hi


def parse_color(name, spec, key="colors"):
    """ColorClass from its dict form {bands: [{h: [lo, hi], s: [...], v: [...]}, ...], draw_bgr: [b, g, r]}."""
    key = "%s.%s" % (key, name)
    if not isinstance(spec, dict):
        raise ValueError("%s must be a mapping with 'bands', got %r" % (key, spec))
    unknown = sorted(set(spec) - {"bands", "draw_bgr"})
    if unknown:
        raise ValueError("%s has unknown key(s) %s (expected 'bands', 'draw_bgr')" % (key, ", ".join(unknown)))
    bands_spec = spec.get("bands")
    if not isinstance(bands_spec, (list, tuple)) or not bands_spec:
        raise ValueError("%s.bands must be a non-empty list of {h, s, v} ranges, got %r" % (key, bands_spec))
    bands = []
    for i, band in enumerate(bands_spec):
        band_key = "%s.bands[%d]" % (key, i)
        if not isinstance(band, dict) or set(band) != {"h", "s", "v"}:
            raise ValueError("%s must be a mapping with exactly the keys h, s, v, got %r" % (band_key, band))
        pairs = [_int_pair(band[ch], "%s.%s" % (band_key, ch), limit) for ch, limit in _CHANNEL_LIMITS]
        bands.append(HSVBand(tuple(p[0] for p in pairs), tuple(p[1] for p in pairs)))
    draw = spec.get("draw_bgr", [255, 255, 255])
    if (
        not isinstance(draw, (list, tuple))
        or len(draw) != 3
        or not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 255 for c in draw)
    ):
        raise ValueError("%s.draw_bgr must be three integers 0-255, got %r" % (key, draw))
    return ColorClass(name, bands, draw)


def parse_colors(colors, key="colors"):
    """Dict name -> ColorClass from the dict form of a colour table."""
    if not isinstance(colors, dict) or not colors:
        raise ValueError("%s must be a non-empty mapping colour name -> spec, got %r" % (key, colors))
    return {str(name): parse_color(str(name), spec, key) for name, spec in colors.items()}


def select_color_set(set_name, color_sets=None, colors=None):
    """The ColorClasses of colour set `set_name`, in the set's order; ValueError naming what is wrong.

    `color_sets` (dict set name -> list of colour names) and `colors` (dict form of the table) default to the
    original's. An unknown set or a set naming an undefined colour is refused, never silently empty.
    """
    color_sets = DEFAULT_COLOR_SETS if color_sets is None else color_sets
    table = parse_colors(DEFAULT_COLORS if colors is None else colors)
    if not isinstance(color_sets, dict) or not color_sets:
        raise ValueError("color_sets must be a non-empty mapping set name -> list of colours, got %r" % color_sets)
    if set_name not in color_sets:
        raise ValueError("unknown colour set %r (known: %s)" % (set_name, ", ".join(sorted(color_sets))))
    names = color_sets[set_name]
    if not isinstance(names, (list, tuple)) or not names:
        raise ValueError("color_sets.%s must be a non-empty list of colour names, got %r" % (set_name, names))
    if len(set(names)) != len(names):
        raise ValueError("color_sets.%s lists a colour twice: %r" % (set_name, names))
    missing = [n for n in names if n not in table]
    if missing:
        raise ValueError(
            "color_sets.%s uses undefined colour(s) %s (defined: %s)"
            % (set_name, ", ".join(map(str, missing)), ", ".join(sorted(table)))
        )
    return [table[n] for n in names]
