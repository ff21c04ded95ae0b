<launch>
  <!-- One uav.launch per drone of uav_names (any number): includes uav.launch for the first name, then itself
       for the rest of the list. -->
  <arg name="uav_names"/>
  <arg name="team" default="$(arg uav_names)" doc="the drones still to start (internal)"/>
  <arg name="mrs_profile" default="1.0"/>
  <arg name="standalone" default="false"/>
  <arg name="custom_config" default=""/>
  <arg name="RUN_TYPE" default="simulation"/>
  <arg name="required" default="false"
       doc="false: one drone's crashed stack does not end the others' (the simulator stays required)"/>
  <arg name="sim_camera" default="false"/>
  <arg name="diagnostics" default="true"/>
  <arg name="first" value="$(eval arg('team').strip('[] ').split(',')[0].strip())"/>
  <arg name="rest" value="$(eval '[' + ','.join(n.strip() for n in arg('team').strip('[] ').split(',')[1:]) + ']')"/>

  <include if="$(eval arg('first') != '')" file="$(find perception_formation)/launch/uav.launch">
    <arg name="UAV_NAME" value="$(arg first)"/>
    <arg name="RUN_TYPE" value="$(arg RUN_TYPE)"/>
    <arg name="uav_names" value="$(arg uav_names)"/>
    <arg name="mrs_profile" value="$(arg mrs_profile)"/>
    <arg name="standalone" value="$(arg standalone)"/>
    <arg name="custom_config" value="$(arg custom_config)"/>
    <arg name="required" value="$(arg required)"/>
    <arg name="sim_camera" value="$(arg sim_camera)"/>
    <arg name="diagnostics" value="$(arg diagnostics)"/>
  </include>
  <include if="$(eval arg('rest') != '[]')" file="$(find perception_formation)/launch/team.launch">
    <arg name="uav_names" value="$(arg uav_names)"/>
    <arg name="team" value="$(arg rest)"/>
    <arg name="mrs_profile" value="$(arg mrs_profile)"/>
    <arg name="standalone" value="$(arg standalone)"/>
    <arg name="custom_config" value="$(arg custom_config)"/>
    <arg name="RUN_TYPE" value="$(arg RUN_TYPE)"/>
    <arg name="required" value="$(arg required)"/>
    <arg name="sim_camera" value="$(arg sim_camera)"/>
    <arg name="diagnostics" value="$(arg diagnostics)"/>
  </include>
</launch>
