"""rospy glue: one component class per node, loadable alone or in the package's nodelet manager."""
