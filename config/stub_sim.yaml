# Stub simulator (/stub_sim). world, uav_names, real_time_factor, mrs_profile and seed come from simulation.launch.
constraints: medium             # slow, medium or fast (MRS-like constraint sets)
publish_clock: true
camera: {width: 640, height: 480, rate: 30.0}   # RealSense D435 colour stream
noise:
  image_sigma: 2.0              # [grey levels] per-pixel image noise
  depth_sigma0: 0.005           # [m] depth noise sigma = sigma0 + k d^2, as BlobDet's sensor model
  depth_sigma_k: 0.002
  missing_depth_fraction: 0.01  # share of depth pixels without data (0)
wind: {sigma: 0.0, tau: 2.0}    # [m], [s] wind-like position disturbance (off)
collision_distance: 1.0         # [m] drones closer than this are reported as a collision
