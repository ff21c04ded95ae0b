# A world the thesis never flew (issue 14): four 0.3 m cubes about 12 m from the take-off point, beyond the default
# 6 m search radius. Objects: position = centre of the body [m] in the world frame, colour = RGB in [0, 1].
name: far_objects
origin: {latitude: 49.365135, longitude: 14.272215}
ground:
  size: [250.0, 250.0]
  texture: grass
  seed: 3
objects:
- name: blue_1
  shape: cube
  size: 0.3
  color: [0, 0, 1]
  position: [11.0, 4.0, 0.0]
- name: red_1
  shape: cube
  size: 0.3
  color: [1, 0, 0]
  position: [12.0, 6.0, 0.0]
- name: blue_2
  shape: cube
  size: 0.3
  color: [0, 0, 1]
  position: [9.0, 7.0, 0.0]
- name: red_2
  shape: cube
  size: 0.3
  color: [1, 0, 0]
  position: [13.0, 3.0, 0.0]
spawns:
- [0.0, 0.0, 0.0]
- [-6.0, 0.0, 0.0]
- [6.0, 0.0, 0.0]
- [0.0, -6.0, 0.0]
- [-6.0, -6.0, 0.0]
safety_area:
  polygon:
  - [-30.0, -30.0]
  - [30.0, -30.0]
  - [30.0, 30.0]
  - [-30.0, 30.0]
  min_height: 0.5
  max_height: 10.0
