cmake_minimum_required(VERSION 3.8)
project(darkstore_bringup)

find_package(ament_cmake REQUIRED)

# Launch and parameter files only (the ROS convention of nav2_bringup).
install(DIRECTORY launch config rviz DESTINATION share/${PROJECT_NAME})

ament_package()
