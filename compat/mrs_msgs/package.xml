<?xml version="1.0"?>
<package format="3">
  <name>mrs_msgs</name>
  <version>1.0.4</version>
  <description>
    Wire-identical subset of the CTU MRS UAV System's mrs_msgs (same package name, same field lines, hence the
    same md5sums), holding only the types perception_formation uses. Built only where the real mrs_msgs is absent.
  </description>
  <maintainer email="perception-formation@example.org">perception_formation developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
