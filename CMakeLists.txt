cmake_minimum_required(VERSION 3.16)
project(avin_ompl VERSION 0.1.0 LANGUAGES CXX)

# AVIN-OMPL: Value Iteration Networks on Multiple Levels of Abstraction, as an OMPL library.
# Layers (dependencies point down only): grid -> search -> data -> learning -> ompl.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(AVIN_BUILD_LEARNING "Build the LibTorch learning layer" ON)
option(AVIN_BUILD_OMPL "Build the OMPL/FCL layer (needs ompl and fcl)" ON)
option(AVIN_BUILD_TESTS "Build the tests" ON)
option(AVIN_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(AVIN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer (Torch-free layers only)" OFF)

set(AVIN_WARNINGS -Wall -Wextra -Wpedantic)

if(AVIN_SANITIZE)
  # Torch and OMPL are not built with sanitizers; only the Torch-free layers are checked.
  set(AVIN_BUILD_LEARNING OFF)
  set(AVIN_BUILD_OMPL OFF)
  set(AVIN_BUILD_BENCHMARKS OFF)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

option(AVIN_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(AVIN_FUZZ)
  # Before the dependencies and src/: fuzz/ switches the Torch and OMPL layers off and instruments the rest.
  add_subdirectory(fuzz)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# --- dependencies: all found up front, so a missing package shows up at configure time ---
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 QUIET)
find_path(STB_INCLUDE_DIR stb_image.h PATHS /usr/include/stb REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options serialization filesystem system)
if(AVIN_BUILD_LEARNING)
  find_package(Torch REQUIRED)
endif()
if(AVIN_BUILD_OMPL)
  find_package(ompl REQUIRED)
  find_package(fcl REQUIRED)
endif()
if(AVIN_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(AVIN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# --- layers ---
add_subdirectory(src)

# --- benchmark runner tool and the planner plugin (OMPL layer) ---
if(TARGET avin_ompl)
  add_subdirectory(plugins)
  add_executable(avin_benchmark tools/avin_benchmark.cpp)
  target_link_libraries(avin_benchmark PRIVATE avin_ompl ${CMAKE_DL_LIBS})
  if(TARGET CLI11::CLI11)
    target_link_libraries(avin_benchmark PRIVATE CLI11::CLI11)
  endif()
  target_compile_options(avin_benchmark PRIVATE ${AVIN_WARNINGS})
  target_compile_definitions(avin_benchmark PRIVATE AVIN_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_benchmark.py")
  install(TARGETS avin_benchmark RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(PROGRAMS scripts/plot_benchmark.py DESTINATION ${CMAKE_INSTALL_DATADIR}/avin_ompl)
endif()

if(AVIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AVIN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# --- installable, exported CMake package: find_package(avin_ompl) ---
install(DIRECTORY include/avin DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT avin_ompl_targets NAMESPACE avin:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avin_ompl)
if(TARGET avin_learning)
  set(AVIN_PACKAGE_HAS_LEARNING 1)
else()
  set(AVIN_PACKAGE_HAS_LEARNING 0)
endif()
if(TARGET avin_ompl)
  set(AVIN_PACKAGE_HAS_OMPL 1)
else()
  set(AVIN_PACKAGE_HAS_OMPL 0)
endif()
configure_package_config_file(cmake/avin_omplConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/avin_omplConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avin_ompl)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/avin_omplConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/avin_omplConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/avin_omplConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avin_ompl)

# --- demos: small programs a user copies from ---
if(TARGET avin_ompl)
  add_executable(plan_lattice demos/plan_lattice.cpp)
  target_link_libraries(plan_lattice PRIVATE avin_ompl)
  if(TARGET avin_learning)
    add_executable(bitstar_value_map demos/bitstar_value_map.cpp)
    target_link_libraries(bitstar_value_map PRIVATE avin_ompl)
    add_executable(plan_each_planner demos/plan_each_planner.cpp)
    target_link_libraries(plan_each_planner PRIVATE avin_ompl)
    add_executable(value_map_search demos/value_map_search.cpp)
    target_link_libraries(value_map_search PRIVATE avin_learning avin_grid)
  endif()
endif()
