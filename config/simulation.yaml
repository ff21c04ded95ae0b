# Simulation (stub simulator or Gazebo): the safety area of the package's worlds (config/worlds/*.yaml).
motion_optimizer:
  safety_area:
    polygon: [[-30.0, -30.0], [30.0, -30.0], [30.0, 30.0], [-30.0, 30.0]]
    min_z: 0.5
    max_z: 10.0
