# A downstream project: finds the installed sharc and links sharc::core. Built by the install_consumer test.
cmake_minimum_required(VERSION 3.22)
project(sharc_consumer LANGUAGES CXX)
find_package(sharc 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sharc::core)
