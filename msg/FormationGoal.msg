# What SensFuse tells this drone's MotionOptimizer: where the formation centre is and how wide the formation is.
std_msgs/Header header          # stamp = time of the estimate; frame_id = shared world frame
bool valid                      # false while no drone has seen the objects
bool ageing                     # true when the underlying estimate has not been refreshed within the ageing timeout
geometry_msgs/Point centroid    # [m] formation centre (goal of the formation)
float64[9] centroid_covariance  # [m^2] 3x3 row-major covariance of the centroid
float64 formation_radius        # [m] radius of the formation circle, follows the objects' spread, never below the minimum
uint32 num_objects              # objects the centroid rests on
