# diagnostic_aggregator's /diagnostics_agg (launch/diagnostics.launch). It starts with no analyzer: each drone's
# uav.launch adds its own group (config/diagnostics_uav.yaml), so the groups follow any uav_names; what no group
# claims shows under "Other".
pub_rate: 1.0
base_path: ""
analyzers: {}
