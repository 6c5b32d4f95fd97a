cmake_minimum_required(VERSION 3.21)
project(irobot_create_msgs)
include(${CMAKE_CURRENT_SOURCE_DIR}/../stand_in.cmake)
stand_in_interfaces("msg/HazardDetection.msg" "msg/HazardDetectionVector.msg" DEPENDENCIES std_msgs)
