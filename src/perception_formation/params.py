"""Declarative parameter tables, checked in one place (the rospy counterpart of the MRS param loader).

A component lists its parameters once, as rows of (name, type, default, rule): `Param("rate/control", float, 5.0,
within(0, 100, "[Hz]"))`. `load` reads every row, in order, through a lookup function (rospy's parameter server in
the nodelets, a dict in the tests) and refuses the first missing, mistyped or refused value with a ParamError that
names the full parameter. A default or a rule may depend on the rows loaded before it (a function of the values so
far), e.g. `search_circle/radius` in [min_radius, max_radius]. No ROS here: the nodelets add the lookup.
"""

import math

#: default of a parameter that must be set
REQUIRED = object()


class ParamError(ValueError):
    """A parameter is missing or has a bad value; the message names the full parameter name."""


class Rule:
    """Admissible values: `test(value, loaded)` (loaded = the values of the rows before) and why, for the message."""

    def __init__(self, test, why):
        self.test = test
        self.why = why


def positive(unit=""):
    return Rule(lambda v, _: v > 0, _join(unit, "> 0"))


def nonnegative(unit=""):
    return Rule(lambda v, _: v >= 0, _join(unit, ">= 0"))


def at_least(low, unit=""):
    return Rule(lambda v, _: v >= low, _join(unit, ">= %s" % low))


def within(low, high, unit="", closed_low=False):
    """(low, high], or [low, high] with closed_low."""
    if closed_low:
        return Rule(lambda v, _: low <= v <= high, _join(unit, "in [%s, %s]" % (low, high)))
    return Rule(lambda v, _: low < v <= high, _join(unit, "in (%s, %s]" % (low, high)))


def one_of(choices):
    choices = tuple(choices)
    return Rule(lambda v, _: v in choices, "one of %s" % ", ".join(str(c) for c in choices))


def non_empty(what="a non-empty value"):
    return Rule(lambda v, _: bool(v), what)


def _join(unit, text):
    return ("%s %s" % (unit, text)) if unit else text


class Param:
    """One row of a table: name (relative to the component), kind (a type or a tuple of types; int is accepted for
    float), default (a value, REQUIRED, or a function of the values loaded before), rule (a Rule or None)."""

    __slots__ = ("name", "kind", "default", "rule")

    def __init__(self, name, kind, default=REQUIRED, rule=None):
        self.name = name
        self.kind = kind
        self.default = default
        self.rule = rule


def checked(full_name, value, kind=None, rule=None, loaded=None):
    """`value` converted and checked as parameter `full_name`; ParamError naming it when the kind or rule refuses."""
    if kind is not None:
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if float in kinds and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if (isinstance(value, bool) and bool not in kinds) or not isinstance(value, kinds):
            raise ParamError(
                "parameter %s must be %s, got %r" % (full_name, " or ".join(k.__name__ for k in kinds), value)
            )
        if isinstance(value, float) and not math.isfinite(value):
            raise ParamError("parameter %s must be finite, got %r" % (full_name, value))
    if rule is not None and not rule.test(value, loaded if loaded is not None else {}):
        raise ParamError("parameter %s = %r is refused%s" % (full_name, value, (": " + rule.why) if rule.why else ""))
    return value


def load(table, lookup, full_name):
    """{name: value} of every row of `table`. lookup(full) -> (found, value); full_name(name) -> the full name."""
    values = {}
    for row in table:
        full = full_name(row.name)
        found, value = lookup(full)
        if not found:
            if row.default is REQUIRED:
                raise ParamError("parameter %s is required but not set" % full)
            value = row.default(values) if callable(row.default) else row.default
        values[row.name] = checked(full, value, row.kind, row.rule, values)
    return values


def refused(group, err):
    """ParamError for a group of parameters (e.g. `/uav1/motion_optimizer/safety_area/*`) a constructor refused."""
    return ParamError("parameters %s/* are refused: %s" % (group, err))


def dict_lookup(params):
    """A lookup over a plain dict of full names (tests and tools)."""
    return lambda full: (full in params, params.get(full))
