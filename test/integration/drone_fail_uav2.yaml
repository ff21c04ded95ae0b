# stub_sim fault for mission_coverage_five_fail.test: uav2 stops responding at 40 s of simulated time (mid-search).
fault:
  drone_fail_uav: uav2
  drone_fail_time: 40.0
