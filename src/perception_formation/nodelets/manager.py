"""The package's nodelet manager: one process per drone that loads the components named in `~components`.

The rospy counterpart of an MRS nodelet manager. Each component gets the same name, private parameters and topics
as when it runs alone (/<uav>/<component>), so launch files and tests cannot tell the difference; a component that
fails to initialise stops the whole manager with a message naming it. Components of one manager hand each other
their messages in-process (nodelets.intraprocess), as C++ nodelets do; other processes still get them over TCPROS.
"""

import importlib
import sys

import rospy

from perception_formation.nodelets import intraprocess
from perception_formation.nodelets.base import ParamError

#: component name -> (module, class)
REGISTRY = {
    "blob_det": ("perception_formation.nodelets.blob_det", "BlobDet"),
    "sens_fuse": ("perception_formation.nodelets.sens_fuse", "SensFuse"),
    "motion_optimizer": ("perception_formation.nodelets.motion_optimizer", "MotionOptimizer"),
    "sim_camera": ("perception_formation.nodelets.sim_camera", "SimCamera"),
}
#: Components the manager loads by default (sim_camera only when the simulator renders in the managers).
DEFAULT_COMPONENTS = ["blob_det", "sens_fuse", "motion_optimizer"]


def load_component(kind, name):
    """Instantiate and initialise one component; raises ParamError / RuntimeError naming it on failure."""
    if kind not in REGISTRY:
        raise ParamError("unknown component %r (known: %s)" % (kind, ", ".join(sorted(REGISTRY))))
    module_name, class_name = REGISTRY[kind]
    component_class = getattr(importlib.import_module(module_name), class_name)
    component = component_class(name)
    component.initialize()
    component.is_initialized = True
    return component


def main():
    rospy.init_node("pf_manager")
    intraprocess.install()
    components_param = rospy.get_param("~components", DEFAULT_COMPONENTS)
    if isinstance(components_param, str):
        components_param = components_param.split()
    if not (
        isinstance(components_param, list) and components_param and all(isinstance(c, str) for c in components_param)
    ):
        rospy.logfatal(
            "[%s] parameter %s must be a non-empty list of component names, got %r",
            rospy.get_name(),
            rospy.resolve_name("~components"),
            components_param,
        )
        sys.exit(2)
    namespace = rospy.get_namespace()
    loaded = []
    for kind in components_param:
        name = rospy.names.ns_join(namespace, kind)
        try:
            loaded.append(load_component(kind, name))
        except ParamError as err:
            rospy.logfatal("[%s] component %s failed to initialise: %s", rospy.get_name(), name, err)
            sys.exit(2)
        except Exception as err:  # a crash in any component's set-up must name that component
            rospy.logfatal(
                "[%s] component %s failed to initialise: %s: %s", rospy.get_name(), name, type(err).__name__, err
            )
            sys.exit(2)
        rospy.loginfo("[%s] loaded %s", rospy.get_name(), name)
    for component in loaded:
        rospy.on_shutdown(component.shutdown)
    rospy.spin()
