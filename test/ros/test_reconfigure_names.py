"""cfg/*.cfg, nodelets/reconfigure.NAMES and the parameter tables agree: every cfg name maps onto a row of its
component's table, no min/max in a cfg clamps a value before the table's checks see it, and the cfg defaults are
the table's (so rqt_reconfigure's 'defaults' are the start-up defaults)."""

import importlib
import math

import pytest

from perception_formation.nodelets import blob_det, motion_optimizer_params, sens_fuse
from perception_formation.nodelets.reconfigure import NAMES

TABLES = {"MotionOptimizer": motion_optimizer_params.PARAMS, "SensFuse": sens_fuse.PARAMS, "BlobDet": blob_det.PARAMS}
#: cfg defaults that the table computes (the mode's process noise) or holds in another form (the colour table)
NOT_COMPARED = {"kalman/q", "colors"}


@pytest.mark.parametrize("kind", sorted(TABLES))
def test_cfg_names_map_onto_table_rows_without_clamping_and_with_the_table_defaults(kind):
    cfg = importlib.import_module("perception_formation.cfg.%sConfig" % kind)
    rows = {row.name: row for row in TABLES[kind]}
    assert sorted(cfg.defaults) == sorted(NAMES[kind])
    for cfg_name, name in NAMES[kind].items():
        assert name in rows, "%s: %s maps onto %s, not a row of the table" % (kind, cfg_name, name)
        low, high = cfg.min[cfg_name], cfg.max[cfg_name]
        if isinstance(low, float) or isinstance(low, int) and not isinstance(low, bool):
            assert low in (-math.inf, -(2**31)) and high in (math.inf, 2**31 - 1), "%s clamps %s" % (kind, cfg_name)
        if name not in NOT_COMPARED:
            assert cfg.defaults[cfg_name] == rows[name].default, "%s: default of %s" % (kind, cfg_name)
