<launch>
  <!-- diagnostic_aggregator: /diagnostics -> /diagnostics_agg, one group per drone (each uav.launch adds its own,
       config/diagnostics_uav.yaml). simulation.launch includes it; on a drone, tmux/uav starts it beside uav.launch. -->
  <node pkg="diagnostic_aggregator" type="aggregator_node" name="diagnostic_aggregator" output="log">
    <rosparam command="load" file="$(find perception_formation)/config/diagnostics_aggregator.yaml"/>
  </node>
</launch>
