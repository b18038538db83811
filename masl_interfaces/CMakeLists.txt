cmake_minimum_required(VERSION 3.8)
project(masl_interfaces)

# ROS from the Jazzy wheels: their exported include directories need pointing here.
include(cmake/wheel_include_fix.cmake)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/GeneSequence.msg"
  "msg/TrialResult.msg"
  "msg/ClanSummary.msg"
  "msg/GenerationSummary.msg"
  "srv/RunAttempt.srv"
  "srv/Predict.srv"
  "srv/GetQuality.srv"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
