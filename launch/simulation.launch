<launch>
  <!-- The stub simulator (MRS-like control manager + rendered RGB-D cameras) and, optionally, every drone's stack. -->
  <arg name="uav_names" default="[uav1, uav2, uav3]"/>
  <arg name="world" default="grass_plane_color_boxes" doc="name in config/worlds or a path to a world YAML"/>
  <arg name="rtf" default="1.0" doc="real-time factor of the simulated clock; 0: free-running (as fast as it can)"/>
  <arg name="lockstep" default="false"
       doc="with rtf 0: each camera frame waits until its drone's BlobDet answered the previous one"/>
  <arg name="mrs_profile" default="1.0"/>
  <arg name="seed" default="0"/>
  <arg name="start_uavs" default="true" doc="false: the simulator only (tmux starts one uav.launch per drone)"/>
  <arg name="standalone" default="false"/>
  <arg name="custom_config" default=""/>
  <arg name="sim_config" default="" doc="YAML of extra stub_sim parameters (noise, faults)"/>
  <arg name="record" default="false" doc="record a rosbag of the mission topics"/>
  <arg name="bag" default="$(env HOME)/.ros/perception_formation.bag"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find perception_formation)/rviz/simulation.rviz"/>
  <arg name="diagnostics" default="true" doc="diagnostic_aggregator: /diagnostics_agg, one group per drone"/>

  <!-- one BLAS thread per node: the nodes' tiny matrices only make BLAS threads spin (docs/performance.md) -->
  <env name="OPENBLAS_NUM_THREADS" value="$(optenv OPENBLAS_NUM_THREADS 1)"/>
  <env name="OMP_NUM_THREADS" value="$(optenv OMP_NUM_THREADS 1)"/>
  <env name="MKL_NUM_THREADS" value="$(optenv MKL_NUM_THREADS 1)"/>
  <!-- each drone's camera renders in its own nodelet manager when this launch starts the managers -->
  <arg name="cameras_in_managers" value="$(eval arg('start_uavs') and not arg('standalone'))"/>

  <param name="/use_sim_time" value="true"/>
  <rosparam param="/uav_names" subst_value="true">$(arg uav_names)</rosparam>

  <node pkg="perception_formation" type="stub_sim" name="stub_sim" output="screen" required="true">
    <rosparam command="load" file="$(find perception_formation)/config/stub_sim.yaml"/>
    <param if="$(arg lockstep)" name="lockstep" value="true"/>
    <rosparam if="$(eval arg('sim_config') != '')" command="load" file="$(arg sim_config)"/>
    <rosparam param="uav_names" subst_value="true">$(arg uav_names)</rosparam>
    <param name="world" value="$(arg world)"/>
    <param name="real_time_factor" value="$(arg rtf)"/>
    <param name="mrs_profile" value="$(arg mrs_profile)" type="str"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="camera/in_drone_managers" value="$(arg cameras_in_managers)"/>
  </node>

  <include if="$(arg diagnostics)" file="$(find perception_formation)/launch/diagnostics.launch"/>

  <group if="$(arg start_uavs)">
    <include file="$(find perception_formation)/launch/team.launch">
      <arg name="uav_names" value="$(arg uav_names)"/>
      <arg name="mrs_profile" value="$(arg mrs_profile)"/>
      <arg name="standalone" value="$(arg standalone)"/>
      <arg name="custom_config" value="$(arg custom_config)"/>
      <arg name="sim_camera" value="$(arg cameras_in_managers)"/>
      <arg name="diagnostics" value="$(arg diagnostics)"/>
    </include>
  </group>

  <node if="$(arg record)" pkg="rosbag" type="record" name="pf_record" output="log"
        args="-O $(arg bag) -e '/[^/]+/(blob_det/detections|sens_fuse/estimate|sens_fuse/goal|motion_optimizer/state|motion_optimizer/claim|motion_optimizer/reference|odometry/odom_main|estimation_manager/odom_main)|/stub_sim/.*|/mission/events' -x '.*image.*'"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
