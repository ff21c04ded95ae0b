"""The image encodings the package reads and writes (sensor_msgs/image_encodings names), each fact once: which
colour and depth encodings BlobDet accepts, their numpy layout and the depth unit."""

import numpy as np

RGB8 = "rgb8"
BGR8 = "bgr8"
DEPTH_MM = "16UC1"  # uint16 millimetres, 0 = no data (RealSense, the stub simulator)
DEPTH_M = "32FC1"  # float32 metres, NaN/inf/<= 0 = no data (Gazebo)

COLOR_ENCODINGS = (BGR8, RGB8)
DEPTH_ENCODINGS = (DEPTH_MM, DEPTH_M)
#: numpy dtype and number of channels of each encoding
LAYOUT = {RGB8: (np.uint8, 3), BGR8: (np.uint8, 3), DEPTH_MM: (np.uint16, 1), DEPTH_M: (np.float32, 1)}
#: metres per unit of each depth encoding
DEPTH_SCALE = {DEPTH_MM: 0.001, DEPTH_M: 1.0}
