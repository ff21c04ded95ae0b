# Field-experiment-like world: 3D-printed red and blue plates (0.3-0.4 m, 1 cm thick) lying on grass.
# Objects: position = centre of the body [m] in the world frame (<uav>/gps_origin or world_origin),
# colour = RGB in [0, 1]. Drones take the spawns in uav_names order. Safety area as in MRS world config.
name: plates_field
origin: {latitude: 49.365135, longitude: 14.272215}
ground:
  size: [250.0, 250.0]
  texture: grass
  seed: 1
objects:
- name: red_plate_1
  shape: disc
  size: 0.35
  color: [0.85, 0.08, 0.1]
  position: [4.0, 3.0, 0.005]
  yaw: 0.0
  thickness: 0.01
- name: blue_plate_1
  shape: square
  size: 0.3
  color: [0.1, 0.35, 0.9]
  position: [6.0, 5.0, 0.005]
  yaw: 0.4
  thickness: 0.01
- name: red_plate_2
  shape: square
  size: 0.4
  color: [0.85, 0.08, 0.1]
  position: [3.0, 6.5, 0.005]
  yaw: 0.2
  thickness: 0.01
- name: blue_plate_2
  shape: disc
  size: 0.4
  color: [0.1, 0.35, 0.9]
  position: [7.0, 2.0, 0.005]
  yaw: 0.0
  thickness: 0.01
- name: red_plate_3
  shape: disc
  size: 0.3
  color: [0.85, 0.08, 0.1]
  position: [5.5, 7.5, 0.005]
  yaw: 0.0
  thickness: 0.01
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
