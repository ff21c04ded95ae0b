# The circle mission tests (mission.test, mission_five_uavs.test, mission_offsets.test): the thesis' widening circle
# (the mission's default is the coverage search) at the speed of the thesis' field experiments (search_circle/omega
# delta 0.0444, i.e. 0.444 m/s), twice the released default, to keep the test's simulated time short.
motion_optimizer:
  search_mode: circle
  search_circle:
    linear_speed: 0.444
