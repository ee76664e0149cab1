# ROS 2 build of the masa_msgs interfaces (colcon build inside a ROS 2 workspace). The MASA build does
# not read this file: it uses interfaces/idl/ with Cyclone's idlc.
cmake_minimum_required(VERSION 3.8)
project(masa_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME} "msg/Track.msg" "msg/Tracks.msg" "msg/Levels.msg" "msg/SoundClass.msg" "msg/Quality.msg" "msg/AgentTiming.msg" "msg/ProcessStats.msg" "msg/BruteRequest.msg" "msg/BruteQualities.msg" DEPENDENCIES std_msgs)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
