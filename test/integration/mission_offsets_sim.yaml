# Stub-simulator parameters of mission_offsets.test: every drone localises with a constant horizontal offset of
# sigma = 1 m per axis (issue 12's target case; seeded by simulation.launch's seed 0: relative offsets between the
# drones 1.7, 1.7 and 3.3 m, beyond the 1.4 m merge gate).
localisation:
  offset_sigma: 1.0
