"""The aggregator's Team group claims the status of every component that reports on /diagnostics."""

import glob
import os
import re

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def reporting_components():
    """Names of the components that start nodelets.diagnostics.Diagnostics (named after their module)."""
    names = []
    for path in glob.glob(os.path.join(ROOT, "src", "perception_formation", "nodelets", "*.py")):
        with open(path) as handle:
            if "self.diagnostics = Diagnostics(self, " in handle.read():
                names.append(os.path.splitext(os.path.basename(path))[0])
    return sorted(names)


def test_the_team_group_claims_every_reporting_component_and_nothing_else():
    with open(os.path.join(ROOT, "config", "diagnostics_aggregator.yaml")) as handle:
        team = yaml.safe_load(handle)["analyzers"]["team"]
    assert team["type"] == "diagnostic_aggregator/GenericAnalyzer"
    patterns = [re.compile(p) for p in team["regex"]]
    components = reporting_components()
    assert components == ["blob_det", "motion_optimizer", "sens_fuse"]
    for uav in ("uav1", "uav10", "red_drone"):
        for component in components:
            assert any(p.search("%s/%s" % (uav, component)) for p in patterns), (uav, component)
    for other in ("uav1/sim_camera", "uav1/control_manager", "realsense2_camera: Frequency", "a/b/sens_fuse"):
        assert not any(p.search(other) for p in patterns), other
