"""The parameter tables: one loader checks every row; a bad value is refused with a message naming its parameter."""

import pytest

from perception_formation.nodelets.motion_optimizer_params import PARAMS, build_controller
from perception_formation.params import (
    Param,
    ParamError,
    Rule,
    dict_lookup,
    load,
    nonnegative,
    one_of,
    positive,
    within,
)

NS = "/uav1/motion_optimizer"


def _full(name):
    return "%s/%s" % (NS, name)


def _load(table, **given):
    return load(table, dict_lookup({_full(k.replace("__", "/")): v for k, v in given.items()}), _full)


def test_defaults_types_and_conversion():
    table = (
        Param("rate", float, 5.0, positive("[Hz]")),
        Param("steps", int, 25),
        Param("mode", str, "a", one_of("ab")),
    )
    assert _load(table) == {"rate": 5.0, "steps": 25, "mode": "a"}
    values = _load(table, rate=7, mode="b")
    assert values["rate"] == 7.0 and isinstance(values["rate"], float) and values["mode"] == "b"


@pytest.mark.parametrize(
    "given,message",
    [
        ({"rate": 0.0}, "parameter /uav1/motion_optimizer/rate = 0.0 is refused: [Hz] > 0"),
        ({"rate": "fast"}, "parameter /uav1/motion_optimizer/rate must be float, got 'fast'"),
        ({"rate": float("nan")}, "parameter /uav1/motion_optimizer/rate must be finite"),
        ({"rate": True}, "parameter /uav1/motion_optimizer/rate must be float, got True"),
        ({"steps": 2.5}, "parameter /uav1/motion_optimizer/steps must be int, got 2.5"),
        ({"mode": "c"}, "parameter /uav1/motion_optimizer/mode = 'c' is refused: one of a, b"),
    ],
)
def test_a_bad_value_is_refused_naming_the_parameter(given, message):
    table = (
        Param("rate", float, 5.0, positive("[Hz]")),
        Param("steps", int, 25),
        Param("mode", str, "a", one_of("ab")),
    )
    with pytest.raises(ParamError) as err:
        _load(table, **given)
    assert message in str(err.value)


def test_required_rows_and_rules_and_defaults_that_depend_on_earlier_rows():
    table = (
        Param("low", float, 1.0, nonnegative()),
        Param("high", float, lambda v: v["low"] * 10, Rule(lambda h, v: h >= v["low"], ">= low")),
        Param("name", str),
    )
    with pytest.raises(ParamError, match="parameter /uav1/motion_optimizer/name is required but not set"):
        _load(table)
    assert _load(table, low=2.0, name="x")["high"] == 20.0
    with pytest.raises(ParamError, match="/uav1/motion_optimizer/high = 1.0 is refused: >= low"):
        _load(table, low=2.0, high=1.0, name="x")
    assert within(0, 100).test(100, {}) and not within(0, 100).test(0, {})
    assert within(0, 1, closed_low=True).test(0, {})


def test_motion_optimizer_defaults_build_the_controller():
    values = _load(PARAMS)
    assert len(values) == len(PARAMS) == len({p.name for p in PARAMS})
    ctrl = build_controller(values, "uav1", ["uav1", "uav2"], _full)
    assert ctrl.formation_height == 5.0 and ctrl.observation_model is None
    assert ctrl.modes.search_radius == 2.0 and ctrl.search_formation_radius == 4.0
    assert ctrl.safety_filter.safety_distance == 1.5
    separation = ctrl.safety_filter.separation
    assert (separation.max_speed, separation.lost_timeout, ctrl.safety_filter.area_margin) == (2.0, 5.0, 0.0)
    values = _load(PARAMS, observation__weight=3.0, observation__camera__width=320, observation__camera__height=240)
    model = build_controller(values, "uav1", ["uav1"], _full).observation_model
    assert (
        model is not None
        and model.sensor.width == 320
        and model.sensor.cx == pytest.approx(values["observation/camera/cx"])
    )


@pytest.mark.parametrize(
    "key,value,named",
    [
        ("variant", "rprop", "variant"),
        ("search_circle/radius", -2.0, "search_circle/radius"),
        ("search_circle/max_radius", 0.5, "search_circle/max_radius"),
        ("search_circle/center", [0.0], "search_circle/center"),
        ("formation_height", 50.0, "formation_height"),
        ("heading_mode", "north", "heading_mode"),
        ("reference_output", "both", "reference_output"),
        ("optimisation/eta_minus", 1.5, "optimisation/*"),
        ("safety_area/polygon", [[0, 0], [1, 1]], "safety_area/*"),
        ("observation/measure", "det", "observation/measure"),
        ("observation/camera/fx", -1.0, "observation/camera/fx"),
        ("rate/control", 0.0, "rate/control"),
        ("cost/goal_width", 0.0, "cost/goal_width"),
        ("lost_timeout", 1.0, "lost_timeout"),
        ("neighbour_max_speed", -1.0, "neighbour_max_speed"),
        ("safety_area/margin", -0.5, "safety_area/margin"),
    ],
)
def test_motion_optimizer_refuses_a_bad_parameter_naming_it(key, value, named):
    with pytest.raises(ParamError) as err:
        build_controller(_load(PARAMS, **{key.replace("/", "__"): value}), "uav1", ["uav1"], _full)
    assert _full(named) in str(err.value)
