std_msgs/Header header
mrs_msgs/Reference reference
