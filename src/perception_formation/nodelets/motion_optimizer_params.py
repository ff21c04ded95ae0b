"""MotionOptimizer's parameters as one table, and the FormationController they describe. ROS-free (the nodelet loads
the table from the parameter server), so the table and every check in it are unit-tested alone."""

import math

from perception_formation.control import motion_modes
from perception_formation.control.cost import DEFAULT_WEIGHTS, CostWeights
from perception_formation.control.coverage_path import Footprint
from perception_formation.control.coverage_search import CoverageSearch
from perception_formation.control.formation import ASSIGNMENTS
from perception_formation.control.formation_controller import HEADING_MODES, FormationController
from perception_formation.control.irprop import IRpropPlus
from perception_formation.control.observation import MEASURES, ObservationModel
from perception_formation.control.optimizer import VARIANTS, FormationOptimizer
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.control.search_circle import SearchCircle
from perception_formation.params import (
    Param,
    ParamError,
    Rule,
    nonnegative,
    one_of,
    positive,
    refused,
    within,
)
from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.safety_area import SafetyArea

RPROP_KEYS = ("eta_plus", "eta_minus", "delta_max", "delta_min", "delta0")
REFERENCE_OUTPUTS = ("service", "topic")
SEARCH_MODES = ("circle", "coverage")


def _d435(values):
    """The RealSense D435 model of the configured image size: the camera defaults."""
    return RGBDSensorModel.realsense_d435(values["observation/camera/width"], values["observation/camera/height"])


def _is_xy(c):
    return isinstance(c, list) and len(c) == 2 and all(isinstance(v, (int, float)) and math.isfinite(v) for v in c)


def _is_polygon_or_empty(p):
    return isinstance(p, list) and (p == [] or (len(p) >= 3 and all(_is_xy(c) for c in p)))


PARAMS = (
    Param("variant", str, "irprop_plus", one_of(VARIANTS)),
    Param("rate/control", float, 5.0, within(0, 100, "[Hz]")),
    Param("rate/state", float, 1.0, within(0, 100, "[Hz]")),
    Param("formation_height", float, 5.0, positive("[m]")),
    Param("heading_mode", str, "fixed", one_of(HEADING_MODES)),
    Param("heading", float, 0.0),
    Param("reference_output", str, "service", one_of(REFERENCE_OUTPUTS)),
    Param("reference_timeout", float, 0.5, positive("[s]")),
    Param("claim_timeout", float, 2.0, positive("[s]")),
    Param(
        "lost_timeout",
        float,
        5.0,
        Rule(
            lambda t, v: t >= v["claim_timeout"],
            "[s] >= claim_timeout: a silent neighbour stays an obstacle this long, then it is dropped with a warning",
        ),
    ),
    Param("goal_timeout", float, 3.0, positive("[s] (also the age limit of the fused objects)")),
    Param("odometry_timeout", float, 1.0, positive("[s]")),
    Param("detections_timeout", float, 1.0, positive("[s]")),
    Param("optimisation/steps", int, 25, positive("iterations")),
    Param("optimisation/eta_plus", float, 1.2),
    Param("optimisation/eta_minus", float, 0.5),
    Param("optimisation/delta_max", float, 1.0),
    Param("optimisation/delta_min", float, 0.005),
    Param("optimisation/delta0", float, 0.5),
    Param("cost/smoothness_weight", float, DEFAULT_WEIGHTS["smoothness"], nonnegative()),
    Param("cost/attraction_weight", float, DEFAULT_WEIGHTS["attraction"], nonnegative()),
    Param("cost/goal_depth", float, DEFAULT_WEIGHTS["goal_depth"], nonnegative()),
    Param("cost/goal_width", float, DEFAULT_WEIGHTS["goal_width"], positive("[m^2]")),
    Param("cost/obstacle_weight", float, DEFAULT_WEIGHTS["obstacle_weight"], nonnegative()),
    Param("cost/obstacle_width", float, DEFAULT_WEIGHTS["obstacle_width"], positive("[m^2]")),
    Param(
        "observation/weight",
        float,
        DEFAULT_WEIGHTS["observation"],
        Rule(lambda w, _: w >= 0, ">= 0 (0 = observation term off)"),
    ),
    Param("observation/measure", str, "logdet", one_of(MEASURES)),
    Param("observation/prior_sigma", float, 1.0, positive("[m]")),
    Param("observation/softness_px", float, 20.0, nonnegative("[px]")),
    Param("observation/camera/width", int, 640, positive("[px]")),
    Param("observation/camera/height", int, 480, positive("[px]")),
    Param("observation/camera/fx", float, lambda v: _d435(v).fx, positive("[px]")),
    Param("observation/camera/fy", float, lambda v: _d435(v).fy, positive("[px]")),
    Param("observation/camera/cx", float, lambda v: _d435(v).cx),
    Param("observation/camera/cy", float, lambda v: _d435(v).cy),
    Param("observation/camera/pixel_sigma", float, 1.0, positive("[px]")),
    Param("observation/camera/depth_sigma0", float, 0.005, nonnegative("[m]")),
    Param("observation/camera/depth_sigma_k", float, 0.002, nonnegative("[1/m]")),
    Param("formation/assignment", str, "hungarian", one_of(ASSIGNMENTS)),
    Param("formation/angle_offset", float, 0.0),
    Param("search_circle/formation_radius", float, 4.0, positive("[m]")),
    Param("search_circle/min_radius", float, 1.0, positive("[m]")),
    Param(
        "search_circle/max_radius",
        float,
        20.0,
        Rule(lambda r, v: r >= v["search_circle/min_radius"], "[m] >= min_radius"),
    ),
    Param(
        "search_circle/radius",
        float,
        2.0,
        Rule(
            lambda r, v: v["search_circle/min_radius"] <= r <= v["search_circle/max_radius"],
            "[m] in [min_radius, max_radius]",
        ),
    ),
    Param("search_circle/center", list, [0.0, 0.0], Rule(lambda c, _: _is_xy(c), "[x, y] in metres")),
    Param("search_circle/linear_speed", float, 0.222, nonnegative("[m/s]")),
    Param("search_mode", str, "coverage", one_of(SEARCH_MODES)),
    Param("coverage/cell_size", float, 0.5, positive("[m] side of a coverage-map cell")),
    Param(
        "coverage/overlap",
        float,
        0.2,
        Rule(lambda o, _: 0 <= o < 1, "in [0, 1): share of the seen strip that neighbouring lanes share"),
    ),
    Param("coverage/edge_margin", float, 0.3, nonnegative("[m] image border in which an object is not counted seen")),
    Param("coverage/threshold", float, 0.99, within(0, 1, "coverage share at which the search is complete")),
    Param("coverage/lookahead", float, 3.0, positive("[m] the goal point leads the drone by at most this")),
    Param("coverage/transit_speed", float, 1.5, positive("[m/s] of the goal point over ground already seen")),
    Param(
        "coverage/polygon",
        list,
        [],
        Rule(lambda p, _: _is_polygon_or_empty(p), "[] (the searching circle's disc) " "or >= 3 [x, y] points"),
    ),
    Param("coverage/summary_rate", float, 2.0, within(0, 100, "[Hz] coverage summary shared with the others")),
    Param("safety_area/polygon", list, [[-125.0, -125.0], [125.0, -125.0], [125.0, 125.0], [-125.0, 125.0]]),
    Param("safety_area/min_z", float, 0.5),
    Param("safety_area/max_z", float, 20.0),
    Param("safety_area/margin", float, 0.0, nonnegative("[m] references and their paths stay this far inside")),
    Param("safety_distance", float, 1.5, nonnegative("[m]")),
    Param(
        "neighbour_max_speed",
        float,
        2.0,
        nonnegative("[m/s] a neighbour's protected radius grows by this times its claim's age"),
    ),
    Param("max_step", float, 3.0, positive("[m]")),
    Param(
        "failsafe/max_tick_failures",
        int,
        5,
        Rule(lambda n, _: n >= 1, "control ticks failing in a row before motion off and hover, >= 1"),
    ),
)


#: CostWeights' argument of each cost parameter
COST_PARAMS = {
    "smoothness": "cost/smoothness_weight",
    "attraction": "cost/attraction_weight",
    "goal_depth": "cost/goal_depth",
    "goal_width": "cost/goal_width",
    "obstacle_weight": "cost/obstacle_weight",
    "obstacle_width": "cost/obstacle_width",
    "observation": "observation/weight",
}


def _optimizer(v, full_name):
    rprop = {key: v["optimisation/" + key] for key in RPROP_KEYS}
    try:
        IRpropPlus(2, **rprop)
    except ValueError as err:
        raise refused(full_name("optimisation"), err)
    weights = CostWeights(**{name: v[key] for name, key in COST_PARAMS.items()})
    return FormationOptimizer(variant=v["variant"], iterations=v["optimisation/steps"], weights=weights, **rprop)


def _camera(v, full_name):
    """The controller's camera model (observation term and coverage footprint)."""
    camera = "observation/camera/"
    try:
        return RGBDSensorModel(
            *(v[camera + key] for key in ("fx", "fy", "cx", "cy", "width", "height")),
            pixel_sigma=v[camera + "pixel_sigma"],
            depth_sigma0=v[camera + "depth_sigma0"],
            depth_sigma_k=v[camera + "depth_sigma_k"],
        )
    except ValueError as err:
        raise refused(full_name("observation/camera"), err)


def _observation_model(v, full_name):
    """The observation term's model, or None while its weight is 0 (the camera is checked either way)."""
    sensor = _camera(v, full_name)
    if v["observation/weight"] <= 0:
        return None
    return ObservationModel(
        sensor,
        v["formation_height"],
        v["observation/measure"],
        v["observation/prior_sigma"],
        v["observation/softness_px"],
    )


def _safety_filter(v, full_name):
    try:
        area = SafetyArea(v["safety_area/polygon"], v["safety_area/min_z"], v["safety_area/max_z"])
    except (ValueError, TypeError) as err:
        raise refused(full_name("safety_area"), err)
    height = v["formation_height"]
    if not area.min_z <= height <= area.max_z:
        raise ParamError(
            "parameter %s = %r is outside the safety area's height band [%r, %r]"
            % (full_name("formation_height"), height, area.min_z, area.max_z)
        )
    return SafetyFilter(
        area,
        v["safety_distance"],
        v["max_step"],
        area_margin=v["safety_area/margin"],
        neighbour_speed=v["neighbour_max_speed"],
        lost_timeout=v["lost_timeout"],
    )


def _coverage_search(v, full_name, uav_name, area):
    """The coverage search of search_mode coverage (lanes for the fixed heading), None in circle mode."""
    if v["search_mode"] != "coverage":
        return None
    if v["heading_mode"] != "fixed":
        raise ParamError(
            "parameter %s = coverage needs %s = fixed (the lanes are planned for one heading), got %r"
            % (full_name("search_mode"), full_name("heading_mode"), v["heading_mode"])
        )
    try:
        return CoverageSearch(
            uav_name,
            Footprint(_camera(v, full_name), v["formation_height"]),
            heading=v["heading"],
            cell=v["coverage/cell_size"],
            overlap=v["coverage/overlap"],
            edge_margin=v["coverage/edge_margin"],
            speed=v["search_circle/linear_speed"],
            threshold=v["coverage/threshold"],
            lookahead=v["coverage/lookahead"],
            transit_speed=v["coverage/transit_speed"],
            safety_area=area,
            area_margin=v["safety_area/margin"],
            polygon=v["coverage/polygon"] or None,
        )
    except ValueError as err:
        raise refused(full_name("coverage"), err)


def build_controller(v, uav_name, uav_names, full_name):
    """The FormationController the loaded values `v` describe; ParamError naming the parameters a part refuses.
    full_name(name) -> the full parameter name, for the messages."""
    modes = motion_modes.MotionModes(
        v["search_circle/radius"],
        v["search_circle/min_radius"],
        v["search_circle/max_radius"],
        v["search_circle/center"],
    )
    safety_filter = _safety_filter(v, full_name)
    return FormationController(
        uav_name,
        uav_names,
        _optimizer(v, full_name),
        safety_filter,
        modes=modes,
        search_circle=SearchCircle(v["search_circle/linear_speed"]),
        assignment=v["formation/assignment"],
        angle_offset=v["formation/angle_offset"],
        search_formation_radius=v["search_circle/formation_radius"],
        formation_height=v["formation_height"],
        heading_mode=v["heading_mode"],
        heading=v["heading"],
        observation_model=_observation_model(v, full_name),
        coverage=_coverage_search(v, full_name, uav_name, safety_filter.area),
    )
