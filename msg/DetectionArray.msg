# All blobs detected in one synchronised RGB-D frame of one drone. Published for every frame, also when empty.
std_msgs/Header header          # stamp = image capture time; frame_id = shared world frame (e.g. uav1/gps_origin)
string uav_name                 # drone whose camera produced the frame
string camera_frame_id          # optical frame of the camera the detections were seen from
geometry_msgs/Point camera_position  # [m] optical centre at capture time, in the header frame
Detection[] detections
