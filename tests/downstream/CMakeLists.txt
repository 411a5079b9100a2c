# A user's project: finds the installed AVIN-OMPL package and plans a 2D query with avin_search.
cmake_minimum_required(VERSION 3.16)
project(avin_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(avin_ompl REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE avin::avin_search)
