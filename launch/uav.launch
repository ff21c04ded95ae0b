<launch>
  <!-- One drone's perception_formation stack in its namespace: BlobDet, SensFuse, MotionOptimizer.
       Parameters are layered: config/default.yaml, then config/$(RUN_TYPE).yaml, then the user's custom_config. -->
  <arg name="UAV_NAME" default="$(optenv UAV_NAME uav1)"/>
  <arg name="RUN_TYPE" default="$(optenv RUN_TYPE simulation)"/>
  <arg name="uav_names" default="[$(arg UAV_NAME)]" doc="YAML list of every drone of the team, own included"/>
  <arg name="mrs_profile" default="1.0" doc="1.0 (old MRS system, gps_origin) or 1.5 (world_origin)"/>
  <arg name="standalone" default="false" doc="true: one process per component; false: one nodelet manager"/>
  <arg name="components" default="blob_det sens_fuse motion_optimizer"/>
  <arg name="custom_config" default="" doc="YAML file layered over the package's configs"/>
  <arg name="respawn" default="false"/>
  <arg name="required" default="$(eval not arg('respawn'))"
       doc="true: the death of this drone's process ends the whole launch (team.launch passes false)"/>
  <arg name="sim_camera" default="false"
       doc="true: the stub simulator's camera of this drone renders in its manager (simulation.launch sets it)"/>
  <arg name="diagnostics" default="true"
       doc="add this drone's group to diagnostic_aggregator (launch/diagnostics.launch) once it runs"/>

  <!-- one BLAS thread per node: the nodes' tiny matrices only make BLAS threads spin (docs/performance.md) -->
  <env name="OPENBLAS_NUM_THREADS" value="$(optenv OPENBLAS_NUM_THREADS 1)"/>
  <env name="OMP_NUM_THREADS" value="$(optenv OMP_NUM_THREADS 1)"/>
  <env name="MKL_NUM_THREADS" value="$(optenv MKL_NUM_THREADS 1)"/>

  <group ns="$(arg UAV_NAME)">
    <rosparam param="uav_names" subst_value="true">$(arg uav_names)</rosparam>
    <param name="mrs_profile" value="$(arg mrs_profile)" type="str"/>
    <rosparam command="load" ns="blob_det" file="$(find perception_formation)/config/colors.yaml"/>
    <rosparam command="load" file="$(find perception_formation)/config/default.yaml"/>
    <rosparam command="load" file="$(find perception_formation)/config/$(arg RUN_TYPE).yaml"/>
    <rosparam if="$(eval arg('custom_config') != '')" command="load" file="$(arg custom_config)"/>
    <!-- every component reads its own name and profile privately -->
    <param name="blob_det/uav_name" value="$(arg UAV_NAME)"/>
    <param name="sens_fuse/uav_name" value="$(arg UAV_NAME)"/>
    <param name="motion_optimizer/uav_name" value="$(arg UAV_NAME)"/>
    <param name="blob_det/mrs_profile" value="$(arg mrs_profile)" type="str"/>
    <param name="sens_fuse/mrs_profile" value="$(arg mrs_profile)" type="str"/>
    <param name="motion_optimizer/mrs_profile" value="$(arg mrs_profile)" type="str"/>

    <!-- add_analyzers starts with "#!/usr/bin/env python3": the launch prefix runs it with the ROS interpreter
         whatever python3 comes first on the PATH (a pyenv Python has no bondpy) -->
    <node if="$(arg diagnostics)" pkg="diagnostic_aggregator" type="add_analyzers" name="diagnostics_group"
          output="log" launch-prefix="/usr/bin/python3">
      <rosparam command="load" file="$(find perception_formation)/config/diagnostics_uav.yaml" subst_value="true"/>
    </node>

    <node unless="$(arg standalone)" pkg="perception_formation" type="nodelet_manager" name="pf_manager"
          output="screen" required="$(arg required)" respawn="$(arg respawn)">
      <param name="components" value="$(eval ('sim_camera ' if arg('sim_camera') else '') + arg('components'))"/>
    </node>

    <group if="$(arg standalone)">
      <node if="$(eval 'blob_det' in arg('components').split())" pkg="perception_formation" type="blob_det"
            name="blob_det" output="screen" required="$(arg required)" respawn="$(arg respawn)"/>
      <node if="$(eval 'sens_fuse' in arg('components').split())" pkg="perception_formation" type="sens_fuse"
            name="sens_fuse" output="screen" required="$(arg required)" respawn="$(arg respawn)"/>
      <node if="$(eval 'motion_optimizer' in arg('components').split())" pkg="perception_formation"
            type="motion_optimizer" name="motion_optimizer" output="screen" required="$(arg required)"
            respawn="$(arg respawn)"/>
    </group>
  </group>
</launch>
