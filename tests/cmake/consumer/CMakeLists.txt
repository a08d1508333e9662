# A downstream project: finds the installed or build-tree screwjet package and uses it.
cmake_minimum_required(VERSION 3.18...3.31)
project(screwjet_consumer LANGUAGES CXX)
find_package(screwjet CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE screwjet::screwjet)
