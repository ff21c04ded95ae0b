# The drone's downward RealSense in the field sessions (tmux/uav): its name and where it sits on the body.
# realsense2_camera runs as `camera:=<camera>` in the drone's namespace with tf_prefix <UAV_NAME>/<camera>, so its
# topics are /<UAV_NAME>/<camera>/... (blob_det/camera/* in config/uav.yaml and config/realworld.yaml must name the
# same camera: test/ros/test_field_session_wiring.py checks it) and its root frame is <UAV_NAME>/<camera>_link.
# launch/camera_mount.launch publishes the static transform <UAV_NAME>/<parent_frame> -> <UAV_NAME>/<camera>_link.
# Measure these on your frame; the defaults are MRS's mount of a down RealSense on an f450 (sensors.launch).
camera_mount:
  camera: down_rgbd
  parent_frame: fcu             # the MRS body frame
  xyz: [0.12, 0.0, -0.05]       # [m] camera link in the body frame (x forward, y left, z up)
  ypr: [0.0, 1.570796327, 0.0]  # [rad] yaw, pitch, roll (ZYX, as static_transform_publisher): pitch pi/2 looks down
