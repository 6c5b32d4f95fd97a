cmake_minimum_required(VERSION 3.21)
project(tf2_msgs)
include(${CMAKE_CURRENT_SOURCE_DIR}/../stand_in.cmake)
stand_in_interfaces("msg/TFMessage.msg" DEPENDENCIES geometry_msgs)
