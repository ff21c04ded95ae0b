<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>perception_formation</name>
  <version>0.1.0</version>
  <description>
    Perception-driven multi-drone formation control: N drones detect coloured objects with downward RGB-D cameras,
    agree on their centroid with a network Kalman filter and fly a formation around it with iRPROP+, through the
    MRS UAV System control-manager interface. Includes a stub simulator with rendered RGB-D cameras.
  </description>
  <maintainer email="perception-formation@example.org">perception_formation developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/uzakotim/formation_v.2</url>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>
  <depend>dynamic_reconfigure</depend>

  <exec_depend>message_runtime</exec_depend>
  <exec_depend>mrs_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rosnode</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosbash</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rostopic</exec_depend>
  <exec_depend>rosparam</exec_depend>
  <exec_depend>rosservice</exec_depend>
  <exec_depend>rospack</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>tmux</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_aggregator</exec_depend>

  <!-- tools/dependencies.tsv lists the same keys (test/unit/test_dependency_manifest.py checks) and what has none -->
  <test_depend>rostest</test_depend>
  <test_depend>genpy</test_depend>
  <test_depend>cv_bridge</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-catkin-tools</test_depend>
  <test_depend>iproute2</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
</package>
