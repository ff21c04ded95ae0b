cmake_minimum_required(VERSION 3.0.2)
project(perception_formation)

# mrs_msgs is a run-time dependency only (none of our messages embeds an MRS type), so the package builds
# whether the real MRS mrs_msgs or the wire-identical compat/mrs_msgs provides it.
find_package(catkin REQUIRED COMPONENTS
  message_generation std_msgs geometry_msgs sensor_msgs nav_msgs visualization_msgs std_srvs dynamic_reconfigure)

catkin_python_setup()

file(GLOB PF_MSG_FILES RELATIVE ${PROJECT_SOURCE_DIR}/msg ${PROJECT_SOURCE_DIR}/msg/*.msg)
file(GLOB PF_SRV_FILES RELATIVE ${PROJECT_SOURCE_DIR}/srv ${PROJECT_SOURCE_DIR}/srv/*.srv)
add_message_files(FILES ${PF_MSG_FILES})
add_service_files(FILES ${PF_SRV_FILES})
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

# perception_formation.cfg.<Component>Config of cfg/*.cfg (dynamic_reconfigure; nodelets/reconfigure.py)
file(GLOB PF_CFG_FILES RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/cfg/*.cfg)
generate_dynamic_reconfigure_options(${PF_CFG_FILES})

catkin_package(CATKIN_DEPENDS message_runtime dynamic_reconfigure std_msgs geometry_msgs sensor_msgs nav_msgs visualization_msgs std_srvs)

# Every executable in scripts/ gets a devel-space relay and an installed copy that start the ROS interpreter
# (PYTHON_EXECUTABLE), whatever python3 comes first in the PATH.
file(GLOB PF_SCRIPTS LIST_DIRECTORIES false ${PROJECT_SOURCE_DIR}/scripts/*)
catkin_install_python(PROGRAMS ${PF_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch config tmux DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} OPTIONAL)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB PF_ROSTESTS RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/test/integration/*.test)
  foreach(pf_test ${PF_ROSTESTS})
    add_rostest(${pf_test})
  endforeach()
endif()
