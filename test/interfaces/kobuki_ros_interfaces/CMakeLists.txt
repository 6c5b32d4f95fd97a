cmake_minimum_required(VERSION 3.21)
project(kobuki_ros_interfaces)
include(${CMAKE_CURRENT_SOURCE_DIR}/../stand_in.cmake)
stand_in_interfaces("msg/BumperEvent.msg")
