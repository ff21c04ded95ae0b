# Thesis test world _test_1: four 0.3 m cubes.
# Objects: position = centre of the body [m] in the world frame (<uav>/gps_origin or world_origin),
# colour = RGB in [0, 1]. Drones take the spawns in uav_names order. Safety area as in MRS world config.
name: test_1
origin: {latitude: 49.365135, longitude: 14.272215}
ground:
  size: [250.0, 250.0]
  texture: grass
  seed: 1
objects:
- name: blue_1
  shape: cube
  size: 0.3
  color: [0, 0, 1]
  position: [4.0, 4.0, 0.0]
- name: cyan_1
  shape: cube
  size: 0.3
  color: [0, 1, 1]
  position: [6.0, 6.0, 0.0]
- name: teal_1
  shape: cube
  size: 0.3
  color: [0.06, 0.87, 0.69]
  position: [4.0, 6.0, 0.0]
- name: red_1
  shape: cube
  size: 0.3
  color: [1, 0, 0]
  position: [6.0, 4.0, 0.0]
spawns:
- [0.0, 0.0, 0.0]
- [-6.0, 0.0, 0.0]
- [6.0, 0.0, 0.0]
- [0.0, -6.0, 0.0]
- [-6.0, -6.0, 0.0]
- [6.0, -6.0, 0.0]
- [-3.0, -3.0, 0.0]
- [3.0, -3.0, 0.0]
safety_area:
  polygon:
  - [-30.0, -30.0]
  - [30.0, -30.0]
  - [30.0, 30.0]
  - [-30.0, 30.0]
  min_height: 0.5
  max_height: 10.0
