# MotionOptimizer parameters of the integration test: test_1's safety area, the defaults otherwise.
safety_area:
  polygon: [[-30.0, -30.0], [30.0, -30.0], [30.0, 30.0], [-30.0, 30.0]]
  min_z: 0.5
  max_z: 10.0
safety_distance: 1.5
max_step: 3.0
formation_height: 5.0
