# Real drones (MRS 1.0.x RUN_TYPE=uav). The RealSense publishes under down_rgbd
# (the camera of config/camera_mount.yaml, which the field session starts).
# The safety area MUST be set to the flying field's (copy it from the MRS world file); this one is deliberately small.
blob_det:
  camera:
    image_topic: down_rgbd/color/image_raw
    depth_topic: down_rgbd/aligned_depth_to_color/image_raw
    info_topic: down_rgbd/color/camera_info
sens_fuse:
  object_map:
    alignment:                  # GPS puts the drones' frames 1-3 m apart: shift each neighbour's map into the own
      enabled: true             # frame by the offset of the objects both have seen (fusion/map_alignment.py,
      inlier_radius: 0.7        # [m] docs/fusion.md "Localisation offsets")
      min_shared: 2             # objects both drones must have before an offset is trusted
      max_offset: 10.5          # [m] largest offset between two drones' frames: map_alignment.offset_bound(2 m),
                                # exceeded with 0.1 % probability when each drone's GPS is off by sigma = 2 m per axis
      max_step: 0.5             # [m] largest move of a neighbour's object per message
      max_rotation: 0.0         # [rad] largest rotation between two drones' frames: 0 for GPS (ENU) frames; a few
                                # degrees (0.1) for frames started with different headings (docs/fusion.md)
motion_optimizer:
  search_mode: circle           # not the coverage search yet: with GPS offsets between the drones each object is
                                # seen by one drone and no map can be aligned until the `mission` runner covers
                                # another disc (test/acceptance/mission_offsets_coverage.test); the commander does
                                # not. Every drone flying the whole circle sees everything
  safety_area:
    polygon: [[-15.0, -15.0], [15.0, -15.0], [15.0, 15.0], [-15.0, 15.0]]
    min_z: 1.5
    max_z: 10.0
