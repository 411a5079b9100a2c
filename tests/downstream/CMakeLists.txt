# A user's project: finds the installed AVIN-OMPL package, plans a 2D query with avin_search, and
# (where the package has the OMPL and learning layers) an SE(2) footprint query with LatticeAStar,
# AVINGuidedSearch and AVINRollout through ompl::geometric::SimpleSetup.
cmake_minimum_required(VERSION 3.16)
project(avin_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(avin_ompl REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE avin::avin_search)
if(TARGET avin::avin_ompl AND TARGET avin::avin_learning)
  set(AVIN_MODELS_DIR "" CACHE PATH "the shipped models (models/ of the source tree)")
  add_executable(downstream_ompl plan_ompl.cpp)
  target_link_libraries(downstream_ompl PRIVATE avin::avin_ompl avin::avin_learning)
  target_compile_definitions(downstream_ompl PRIVATE AVIN_MODELS_DIR="${AVIN_MODELS_DIR}")
endif()
