# The coverage mission tests: the cooperative coverage search at the speed of the thesis' field experiments.
motion_optimizer:
  search_mode: coverage
  search_circle:
    linear_speed: 0.444
