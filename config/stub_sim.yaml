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
# Localisation error of every drone (sim/localisation.py; seeded by the seed): odometry and tf carry it, the cameras
# render from the true pose. GPS between drones: offsets of 1-3 m. All 0 = perfect localisation.
localisation:
  offset_sigma: 0.0             # [m] per axis, constant horizontal offset (GPS bias)
  drift_sigma: 0.0              # [m/sqrt(s)] per axis, random-walk drift (std of one second's drift)
  heading_sigma: 0.0            # [rad] constant heading offset (compass), at most pi/4
collision_distance: 1.0         # [m] drones closer than this are reported as a collision
