"""Field tuning of a component through dynamic_reconfigure (rqt_reconfigure, dynparam), checked like its start-up.

A cfg/<Component>.cfg name maps onto one row of the component's parameter table (NAMES below). A request is
checked by the same table (params.load over the values in force with the request laid over them, so every rule and
cross-row rule applies), then the component's swap(values, changed) builds the new parts with the same builders as
at start-up and swaps them in, raising ParamError when one refuses. A refused request leaves the old values in
force and answers with them; a change or a refusal is logged, and `last` (in the MotionState and the diagnostics)
says which. The server's first call, made with the cfg's
defaults when it starts, only publishes the values the component started with.
"""

import rospy
import yaml
from dynamic_reconfigure.server import Server

from perception_formation.nodelets.motion_optimizer_params import build_controller
from perception_formation.params import ParamError, Rule, checked, dict_lookup, load, refused
from perception_formation.perception.color_sets import DEFAULT_COLORS
from perception_formation.perception.projection import RGBDCamera

#: cfg name -> the parameter table's row, per component
NAMES = {
    "MotionOptimizer": {
        "smoothness_weight": "cost/smoothness_weight",
        "attraction_weight": "cost/attraction_weight",
        "goal_depth": "cost/goal_depth",
        "goal_width": "cost/goal_width",
        "obstacle_weight": "cost/obstacle_weight",
        "obstacle_width": "cost/obstacle_width",
        "observation_weight": "observation/weight",
        "steps": "optimisation/steps",
        "eta_plus": "optimisation/eta_plus",
        "eta_minus": "optimisation/eta_minus",
        "delta_max": "optimisation/delta_max",
        "delta_min": "optimisation/delta_min",
        "delta0": "optimisation/delta0",
        "search_speed": "search_circle/linear_speed",
        "search_radius": "search_circle/radius",
        "search_min_radius": "search_circle/min_radius",
        "search_formation_radius": "search_circle/formation_radius",
        "safety_distance": "safety_distance",
    },
    "SensFuse": {
        "gate_chi2": "gate/chi2",
        "gate_confirm_count": "gate/confirm_count",
        "neighbour_timeout": "neighbour_timeout",
        "ageing_timeout": "ageing_timeout",
        "kalman_q": "kalman/q",
        "measurement_noise": "centroid_memory/measurement_noise",
        "added_noise": "object_map/added_noise",
        "averaging": "averaging",
    },
    "BlobDet": {
        "hsv_ranges": "colors",
        "min_blob_area": "min_blob_area",
        "min_depth": "min_depth",
        "max_depth": "max_depth",
    },
}


def checked_values(table, values, changed, full_name, extra=None):
    """The full values of `table` with `changed` laid over `values`, checked by every row's rule (ParamError naming
    the parameter otherwise); `extra`: {name: Rule} checked on top (e.g. the safety distance's floor)."""
    merged = dict(values, **changed)
    result = load(table, dict_lookup({full_name(k): v for k, v in merged.items()}), full_name)
    for name, rule in (extra or {}).items():
        checked(full_name(name), result[name], None, rule, result)
    return result


def at_least_floor(floor, unit=""):
    """Rule: a value may only grow above the start-up `floor`."""
    return Rule(lambda v, _: v >= floor, "%s may only grow above the configured floor %r" % (unit, floor))


class Reconfigure:
    """The dynamic_reconfigure server of `component` (services under its own name).

    table, values: the component's parameter table and the values it started with; swap(values, changed) builds
    and swaps in the parts the checked `values` describe (ParamError when one refuses them); extra: {name: Rule}
    beyond the table; codecs: {name: (to_cfg, from_cfg)} for a value the cfg holds in another form (from_cfg(text,
    values) raises ParamError)."""

    def __init__(self, component, kind, config_type, table, values, swap, extra=None, codecs=None):
        self.component = component
        self.names = NAMES[kind]
        self.table, self.values, self.swap, self.extra = table, dict(values), swap, extra
        self.codecs = codecs or {}
        self.last = ""
        self._started = False
        self.server = Server(config_type, self._on_request, namespace=component.name)

    def _to_cfg(self, name):
        codec = self.codecs.get(name)
        return codec[0](self.values) if codec else self.values[name]

    def _config(self, config):
        for cfg_name, name in self.names.items():
            config[cfg_name] = self._to_cfg(name)
        return config

    def _requested(self, config):
        """{table name: value} of what the request changes (ParamError when a value cannot be read)."""
        changed = {}
        for cfg, name in self.names.items():
            if config[cfg] == self._to_cfg(name):
                continue
            codec = self.codecs.get(name)
            changed[name] = codec[1](config[cfg], self.values) if codec else config[cfg]
        return changed

    def _on_request(self, config, _level):
        if not self._started:  # the server's own first call carries the cfg's defaults, not a request
            self._started = True
            return self._config(config)
        try:
            changed = self._requested(config)
            if not changed:
                return self._config(config)
            text = ", ".join("%s = %r" % (name, changed[name]) for name in sorted(changed))
            with self.component.lock:
                values = checked_values(self.table, self.values, changed, self.component.private, self.extra)
                self.swap(values, changed)
                self.values = values
        except ParamError as err:
            self.last = "refused: %s" % err
            rospy.logwarn("[%s] reconfigure %s; the old values stay" % (self.component.name, self.last))
            return self._config(config)
        self.last = "set " + text
        rospy.loginfo("[%s] reconfigure: %s" % (self.component.name, self.last))
        return self._config(config)

    def shutdown(self):
        self.server.set_service.shutdown()


# -- the three components ------------------------------------------------------------------------------------------
def motion_optimizer_server(node, table, values):
    """MotionOptimizer's server: a new controller is built from the checked values (build_controller, as at start)
    and its tunable parts replace the running one's, which keeps its modes, phase and slot (the iRPROP+ step sizes
    start again). The safety distance may only grow above the start-up value."""
    from perception_formation.cfg import MotionOptimizerConfig  # generated by catkin: in the built workspace only

    def swap(v, changed):
        new = build_controller(v, node.uav_name, node.uav_names, node.private)
        c = node.controller
        c.optimizer, c.safety_filter, c.search_circle = new.optimizer, new.safety_filter, new.search_circle
        c.observation_model, c.search_formation_radius = new.observation_model, new.search_formation_radius
        c.modes.min_radius, c.modes.max_radius = new.modes.min_radius, new.modes.max_radius
        if "search_circle/radius" in changed:
            c.modes.set_search_circle(radius=v["search_circle/radius"])  # in [min, max]: the table checked it

    floor = {"safety_distance": at_least_floor(values["safety_distance"], "[m]")}
    return Reconfigure(node, "MotionOptimizer", MotionOptimizerConfig, table, values, swap, floor)


def sens_fuse_server(node, table, values):
    """SensFuse's server: the checked values' FusionConfig (node.fusion_config, as at start) is applied to the
    running filter (CentroidFusion.retune keeps the estimate, the map and the neighbours)."""
    from perception_formation.cfg import SensFuseConfig  # generated by catkin

    def swap(v, _changed):
        try:
            node.fusion.retune(node.fusion_config(v))
        except ValueError as err:
            raise refused(node.name, err)
        node.ageing_timeout = v["ageing_timeout"]

    return Reconfigure(node, "SensFuse", SensFuseConfig, table, values, swap)


def _active_colors(values):
    colors = dict(DEFAULT_COLORS)
    colors.update(values["colors"])
    return colors, values["color_sets"].get(values["color_set"], [])


def _hsv_to_cfg(node):
    def encode(values):
        colors, active = _active_colors(values)
        text = yaml.safe_dump({n: colors[n]["bands"] for n in active if n in colors}, default_flow_style=True)
        return text.strip()

    return encode


def _hsv_from_cfg(node):
    def decode(text, values):
        colors, active = _active_colors(values)
        try:
            bands = yaml.safe_load(text)
        except yaml.YAMLError as err:
            raise ParamError("parameter %s is not YAML: %s" % (node.private("hsv_ranges"), err))
        if not isinstance(bands, dict) or not set(bands) <= set(active):
            raise ParamError(
                "parameter %s = %r is refused: a mapping of colours of the active set (%s) to their bands"
                % (node.private("hsv_ranges"), text, ", ".join(active))
            )
        return dict(colors, **{name: dict(colors[name], bands=b) for name, b in bands.items()})

    return decode


def blob_det_server(node, table, values):
    """BlobDet's server: the detector and the camera model are rebuilt from the checked values (node.build_locator,
    node.camera_noise, as at start); `hsv_ranges` is the active colour set's bands as YAML."""
    from perception_formation.cfg import BlobDetConfig  # generated by catkin

    def swap(v, _changed):
        node.locator = node.build_locator(v)
        noise = node.camera_noise(v)
        try:
            camera = None if node.camera is None else RGBDCamera(node.camera.intrinsics, **noise)
        except ValueError as err:
            raise refused(node.name, err)
        node.locator, node.noise, node.camera = node.build_locator(v), noise, camera

    codecs = {"colors": (_hsv_to_cfg(node), _hsv_from_cfg(node))}
    return Reconfigure(node, "BlobDet", BlobDetConfig, table, values, swap, codecs=codecs)
