cmake_minimum_required(VERSION 3.8)
project(darkstore_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(action_msgs REQUIRED)

set(msg_files
  "msg/FleetRobotState.msg"
  "msg/FleetState.msg"
  "msg/Layout.msg"
  "msg/Move.msg"
  "msg/PickList.msg"
  "msg/PickListStatus.msg"
  "msg/RobotState.msg"
  "msg/Slot.msg"
)

set(srv_files
  "srv/CancelPickList.srv"
  "srv/LoadLayout.srv"
  "srv/RecomputeLayout.srv"
  "srv/ResetRobot.srv"
  "srv/SetRobotPaused.srv"
  "srv/StartTask.srv"
)

set(action_files
  "action/ComputeLayout.action"
  "action/ExecutePickList.action"
)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  ${srv_files}
  ${action_files}
  DEPENDENCIES builtin_interfaces std_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)

ament_package()
