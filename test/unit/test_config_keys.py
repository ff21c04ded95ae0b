"""No dead parameters: every key of the package's YAML configs is a parameter its component actually reads."""

import os

import pytest
import yaml

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
NODELETS = os.path.join(ROOT, "src", "perception_formation", "nodelets")
#: the modules that read a component's parameters (stub_sim's camera and noise: the camera settings it shares with
#: sim_camera, which renders in the drones' managers)
COMPONENT_FILES = {
    "blob_det": ("blob_det.py",),
    "sens_fuse": ("sens_fuse.py",),
    "motion_optimizer": ("motion_optimizer.py", "motion_optimizer_params.py"),
    "stub_sim": ("stub_sim.py", "sim_camera.py"),
}
#: subtrees that are one dict-valued parameter, not a tree of parameters
DICT_PARAMETERS = {"colors", "color_sets", "camera", "wind"}


def _leaf_keys(tree, prefix=""):
    for key, value in tree.items():
        name = prefix + key
        if isinstance(value, dict) and key not in DICT_PARAMETERS:
            yield from _leaf_keys(value, name + "/")
        elif isinstance(value, dict) and prefix == "" and key in ("camera", "wind"):
            for sub in value:
                yield name + "/" + sub
        else:
            yield name


def _read(path):
    with open(path) as handle:
        return handle.read()


def _cases():
    for config in ("default.yaml", "simulation.yaml", "uav.yaml", "realworld.yaml"):
        tree = yaml.safe_load(_read(os.path.join(ROOT, "config", config))) or {}
        for component, subtree in tree.items():
            for key in _leaf_keys(subtree):
                yield config, component, key
    for key in yaml.safe_load(_read(os.path.join(ROOT, "config", "colors.yaml"))):
        yield "colors.yaml", "blob_det", key
    for key in _leaf_keys(yaml.safe_load(_read(os.path.join(ROOT, "config", "stub_sim.yaml")))):
        yield "stub_sim.yaml", "stub_sim", key


@pytest.mark.parametrize("config,component,key", sorted(set(_cases())))
def test_config_key_is_read_by_its_component(config, component, key):
    source = "".join(_read(os.path.join(NODELETS, name)) for name in COMPONENT_FILES[component])
    assert '"%s"' % key in source, "%s: %s/%s is not a parameter of %s" % (config, component, key, component)
