# diagnostic_aggregator's /diagnostics_agg (launch/diagnostics.launch). Each drone's uav.launch adds its own group
# (config/diagnostics_uav.yaml), so the groups follow any uav_names; what no group claims shows under "Other".
# "Team" holds every drone's components (status "<uav>/<component>", nodelets/diagnostics.py): its level is the
# worst of the team, and it is stale until the first drone reports. It also keeps the aggregator from starting
# with no analyzer, which it logs as an error.
pub_rate: 1.0
base_path: ""
analyzers:
  team:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Team
    regex: ["^[^/]+/(blob_det|sens_fuse|motion_optimizer)$"]
    timeout: 5.0
