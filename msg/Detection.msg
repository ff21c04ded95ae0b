# One coloured blob seen in one camera frame, projected into the shared world frame.
string color                    # colour label of the colour set, e.g. "red"
geometry_msgs/Point position    # [m] blob centre in the header frame of the DetectionArray (shared world frame)
float64[9] position_covariance  # [m^2] 3x3 row-major covariance of position, same frame
float64 pixel_area              # [px^2] contour area of the blob
float64 pixel_u                 # [px] blob centre, image column
float64 pixel_v                 # [px] blob centre, image row
float64 depth                   # [m] distance along the optical axis used for the projection
