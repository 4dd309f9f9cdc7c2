# The ROS 2 interface package zulu_msgs: the .msg twins of the Rust structs in src/.
# Build with colcon in a ROS 2 workspace (docs/ros2.md), or with plain cmake against the
# PyPI Jazzy wheels (tests/ros2/setup_venv.sh).
cmake_minimum_required(VERSION 3.16)
project(zulu_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SensorFrame.msg"
  "msg/ActuatorCommand.msg"
  "msg/FswTelemetry.msg"
  "msg/PlantTruth.msg"
  "msg/Health.msg"
  "msg/GroundCommand.msg"
  "msg/GroundCommandVerdict.msg"
  DEPENDENCIES builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
