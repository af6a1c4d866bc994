# A project outside the agglofit tree that uses the installed package (tests/install/consumer.cmake
# builds it against a fresh install): find_package(agglofit) and its three libraries.
cmake_minimum_required(VERSION 3.25)
project(agglofit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(agglofit 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE agglofit::calibration)
