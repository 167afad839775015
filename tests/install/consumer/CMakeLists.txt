# A stand-alone project that uses an installed shlight the way another
# renderer would: find_package(shlight) and link its libraries.
cmake_minimum_required(VERSION 3.25)
project(shlight_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(shlight REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE shlight::sh)
