<launch>
  <!-- The static transform <UAV_NAME>/fcu -> <UAV_NAME>/<camera>_link of a field drone's RealSense
       (perception_formation.camera_mount); the values are in config/camera_mount.yaml, or the file given as config. -->
  <arg name="UAV_NAME" default="$(optenv UAV_NAME uav1)"/>
  <arg name="config" default="$(find perception_formation)/config/camera_mount.yaml"/>
  <group ns="$(arg UAV_NAME)">
    <node pkg="perception_formation" type="camera_mount" name="camera_mount" output="screen" required="true">
      <rosparam command="load" file="$(arg config)"/>
      <param name="uav_name" value="$(arg UAV_NAME)"/>
    </node>
  </group>
</launch>
