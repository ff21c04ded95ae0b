# mission_offsets.test with heading offsets too (not part of make test; rerun: rostest perception_formation
# mission_offsets.test sim_config:=$(rospack find perception_formation)/test/integration/mission_offsets_heading_sim.yaml):
# sigma = 1 m offsets as mission_offsets_sim.yaml and a heading offset of sigma = 0.05 rad per drone (seed 0: 0.094,
# -0.053 and 0.043 rad).
localisation:
  offset_sigma: 1.0
  heading_sigma: 0.05
