# One tracked object of a drone's object map.
uint32 id                       # local track id, unique within the publishing drone only
string color                    # colour label
geometry_msgs/Point position    # [m] in the shared world frame
float64[9] position_covariance  # [m^2] 3x3 row-major
uint32 num_measurements         # detections merged into this object so far
bool confirmed                  # seen often enough to count towards the centroid
