cmake_minimum_required(VERSION 3.0.2)
project(mrs_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs)

add_message_files(FILES
  Reference.msg
  ReferenceStamped.msg
  Float64Stamped.msg
  PoseWithCovarianceIdentified.msg
  PoseWithCovarianceArrayStamped.msg
  TrackerStatus.msg
  ControllerStatus.msg
  ControlManagerDiagnostics.msg
)
add_service_files(FILES
  ReferenceStampedSrv.srv
  ReferenceSrv.srv
  Vec4.srv
  Vec1.srv
  String.srv
)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)
