# One drone's group of /diagnostics_agg, added by uav.launch through diagnostic_aggregator/add_analyzers with
# $(arg UAV_NAME) substituted: every status named "<uav>/..." (BlobDet, SensFuse, MotionOptimizer; see
# nodelets/diagnostics.py) is shown as /<uav>/<component>; the group's level is its worst component's.
analyzers:
  $(arg UAV_NAME):
    type: diagnostic_aggregator/GenericAnalyzer
    path: $(arg UAV_NAME)
    startswith: ["$(arg UAV_NAME)/"]
    remove_prefix: ["$(arg UAV_NAME)/"]
    timeout: 5.0
