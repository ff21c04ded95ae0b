# A drone's fused estimate of the centroid of the objects (network Kalman filter output), shared between drones.
std_msgs/Header header          # stamp = time of the newest measurement the estimate includes; frame_id = shared world frame
string uav_name                 # drone that made this estimate
bool valid                      # false until the drone has a measurement-based estimate
bool ageing                     # true when no new measurement arrived within the ageing timeout (estimate kept, not moved)
geometry_msgs/Point position    # [m] centroid of the objects
geometry_msgs/Vector3 velocity  # [m/s] centroid velocity
float64[36] covariance          # 6x6 row-major covariance of (x, y, z, vx, vy, vz), [m^2], [m^2/s], [m^2/s^2]
uint32 num_objects              # objects the centroid rests on
uint32 num_measurements         # measurements fused so far (own and neighbours' shared estimates not counted)
float64 spread_radius           # [m] horizontal spread of the objects around the centroid
ObjectEstimate[] objects        # object map (object_map mode only; empty in centroid_memory mode)
