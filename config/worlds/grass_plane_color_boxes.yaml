# The thesis' simulation world (V2 worlds/grass_plane_color_boxes.world): 11 static 0.3 m cubes, centre at z = 0.
# Objects: position = centre of the body [m] in the world frame (<uav>/gps_origin or world_origin),
# colour = RGB in [0, 1]. Drones take the spawns in uav_names order. Safety area as in MRS world config.
name: grass_plane_color_boxes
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
  position: [5.0, 5.0, 0.0]
- name: blue_2
  shape: cube
  size: 0.3
  color: [0, 0, 1]
  position: [8.0, 2.0, 0.0]
- name: cyan_1
  shape: cube
  size: 0.3
  color: [0, 1, 1]
  position: [7.0, 7.0, 0.0]
- name: teal_1
  shape: cube
  size: 0.3
  color: [0.06, 0.87, 0.69]
  position: [3.0, 4.0, 0.0]
- name: teal_2
  shape: cube
  size: 0.3
  color: [0.06, 0.87, 0.69]
  position: [9.0, 7.0, 0.0]
- name: red_1
  shape: cube
  size: 0.3
  color: [1, 0, 0]
  position: [5.0, 8.0, 0.0]
- name: red_2
  shape: cube
  size: 0.3
  color: [1, 0, 0]
  position: [2.0, 4.0, 0.0]
- name: red_3
  shape: cube
  size: 0.3
  color: [1, 0, 0]
  position: [3.0, 6.0, 0.0]
- name: pink_1
  shape: cube
  size: 0.3
  color: [1, 0.3, 0.44]
  position: [9.0, 10.0, 0.0]
- name: dark_red_1
  shape: cube
  size: 0.3
  color: [0.75, 0, 0]
  position: [7.0, 6.0, 0.0]
- name: dark_blue_1
  shape: cube
  size: 0.3
  color: [0, 0, 0.75]
  position: [9.0, 4.0, 0.0]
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
