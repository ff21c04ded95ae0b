# Real drones (MRS 1.5 RUN_TYPE=realworld). The RealSense publishes under down_rgbd
# (the camera of config/camera_mount.yaml, which the field session starts).
# The safety area MUST be set to the flying field's (copy it from the MRS world file); this one is deliberately small.
blob_det:
  camera:
    image_topic: down_rgbd/color/image_raw
    depth_topic: down_rgbd/aligned_depth_to_color/image_raw
    info_topic: down_rgbd/color/camera_info
motion_optimizer:
  safety_area:
    polygon: [[-15.0, -15.0], [15.0, -15.0], [15.0, 15.0], [-15.0, 15.0]]
    min_z: 1.5
    max_z: 10.0
