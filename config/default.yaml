# perception_formation parameters common to simulation and field (loaded into /<UAV_NAME>/ by uav.launch).
# Layered: this file, then config/$RUN_TYPE.yaml, then the user's custom_config. Every key here is read by its
# component and checked at start (a bad value stops the node with a message naming the parameter).
# The colour table and colour sets of blob_det are in config/colors.yaml.

blob_det:
  min_blob_area: 200.0          # [px^2] contours above this area are blobs (original: 200)
  morphology: 0                 # kernel [px] of an opening + closing of the masks, 0 = off (original: off)
  contour_retrieval: tree       # tree: every contour incl. holes (original RETR_TREE); external: outer only
  skip_first_frames: 10         # frames ignored after start (original: 10)
  sync_slop: 0.05               # [s] RGB/depth approximate-time synchronisation
  tf_timeout: 0.05              # [s] wait for the camera pose at the image stamp
  pixel_sigma: 1.0              # [px] pixel noise of a blob centre
  depth_sigma0: 0.005           # [m] depth noise at 0 m
  depth_sigma_k: 0.002          # [1/m] depth noise growth: sigma = sigma0 + k d^2
  min_depth: 0.2                # [m] valid depth range
  max_depth: 15.0
  min_depth_fraction: 0.3       # share of a blob's pixels that need valid depth
  camera:
    image_topic: rgbd_down/color/image_raw
    depth_topic: rgbd_down/aligned_depth_to_color/image_raw
    info_topic: rgbd_down/color/camera_info

motion_optimizer:
  variant: irprop_plus          # irprop_plus (correct algorithm) or legacy_v2 (the original's iteration, defects included)
  rate:
    control: 5.0                # [Hz] control tick: one iRPROP+ solve and one reference
    state: 1.0                  # [Hz] motion state republished (also on every change)
  formation_height: 5.0         # [m] z of every reference
  heading_mode: fixed           # fixed (heading below) or face_centroid
  heading: 0.0                  # [rad]
  reference_output: service     # service (control_manager/reference srv) or topic
  reference_timeout: 0.5        # [s] a reference call hanging longer is abandoned
  claim_timeout: 2.0            # [s] older claims are out of the formation (the safety filter: lost_timeout)
  goal_timeout: 3.0             # [s]
  odometry_timeout: 1.0         # [s]
  optimisation:
    steps: 25                   # iRPROP+ iterations per tick (original: 25)
    eta_plus: 1.2
    eta_minus: 0.5
    delta_max: 1.0
    delta_min: 0.005
    delta0: 0.5
  cost:                         # original weights (thesis ch. 4, formation_v.2 Optimiser.cpp), except:
    smoothness_weight: 2.0      # original 8: 1/9 of the way per tick, too slow in closed loop (docs/control.md)
    attraction_weight: 1.0
    goal_depth: 5.0
    goal_width: 25.0            # [m^2]
    obstacle_weight: 25.0
    obstacle_width: 4.0         # [m^2]
  observation:
    weight: 0.0                 # > 0 turns on the observation term (predicted fused covariance), see docs/control.md
    measure: logdet             # logdet or trace
  formation:
    assignment: hungarian       # hungarian (optimal, conflict-free) or greedy (original rule)
    angle_offset: 0.0           # [rad] of slot 0
  search_circle:
    formation_radius: 4.0       # [m] triangle radius around the virtual point while searching (original: 4)
    radius: 2.0                 # [m] initial searching-circle radius (original: 2)
    min_radius: 1.0
    max_radius: 20.0
    linear_speed: 0.222         # [m/s] of the virtual point in automatic mode (original: 0.222)
  search_mode: coverage         # coverage (cooperative coverage search) or circle (the thesis' widening circle)
  coverage:                     # search_mode coverage: the disc of search_circle centre/radius, split per drone
    cell_size: 0.5              # [m] coverage-map cell
    overlap: 0.2                # share of the seen strip that neighbouring lanes share
    edge_margin: 0.3            # [m] image border in which an object does not count as seen
    threshold: 0.99             # coverage share at which the search is complete (the drones hold)
    lookahead: 3.0              # [m] the goal point (moving at search_circle/linear_speed) leads the drone by <= this
    transit_speed: 1.5          # [m/s] of the goal point over ground already seen (MRS medium constraints: 2)
    polygon: []                 # [[x, y], ...] a polygon region instead of the disc ([] = the disc)
    summary_rate: 2.0           # [Hz] coverage map shared on motion_optimizer/coverage
  safety_distance: 1.5          # [m] never send a reference closer than this to a fresh neighbour
  max_step: 3.0                 # [m] longest reference step from the current position
