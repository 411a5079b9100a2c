# One target per layer; sources are picked up per layer directory.
function(avin_layer name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  add_library(${name} ${srcs})
  add_library(avin::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(${name} PRIVATE ${AVIN_WARNINGS})
  install(TARGETS ${name} EXPORT avin_ompl_targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# grid: occupancy grids, map I/O, footprints, generators, rendering. Standard library only in its headers.
avin_layer(avin_grid grid)
target_link_libraries(avin_grid PRIVATE yaml-cpp)
target_include_directories(avin_grid PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(avin_grid PUBLIC Threads::Threads)

# search: A* core, 2D grid and SE(2) lattice environments, heuristics.
avin_layer(avin_search search)
target_link_libraries(avin_search PUBLIC avin_grid)

# data: expert datasets (generation, binary format, task sets).
avin_layer(avin_data data)
target_link_libraries(avin_data PUBLIC avin_search)

if(AVIN_BUILD_LEARNING AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/learning)
  avin_layer(avin_learning learning)
  target_link_libraries(avin_learning PUBLIC avin_data PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
  target_include_directories(avin_learning PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/learning)
endif()

if(AVIN_BUILD_OMPL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ompl)
  # OMPL exports variables only: wrap them in an interface target.
  add_library(avin_ompl_deps INTERFACE)
  target_include_directories(avin_ompl_deps SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(avin_ompl_deps INTERFACE ${OMPL_LIBRARIES} Boost::serialization Boost::filesystem Boost::system)
  install(TARGETS avin_ompl_deps EXPORT avin_ompl_targets)
  avin_layer(avin_ompl ompl)
  target_link_libraries(avin_ompl PUBLIC avin_data avin_ompl_deps PRIVATE fcl)
  target_link_libraries(avin_ompl PUBLIC ${CMAKE_DL_LIBS})  # plugin loading (dlopen)
  target_compile_definitions(avin_ompl PRIVATE AVIN_VERSION="${PROJECT_VERSION}")
  if(TARGET avin_learning)
    target_link_libraries(avin_ompl PUBLIC avin_learning)
    target_compile_definitions(avin_ompl PUBLIC AVIN_HAVE_LEARNING=1)
  endif()
endif()

# The avin command-line tool.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(avin ${cli_srcs})
target_compile_options(avin PRIVATE ${AVIN_WARNINGS})
target_link_libraries(avin PRIVATE avin_data)
if(TARGET avin_learning)
  target_link_libraries(avin PRIVATE avin_learning nlohmann_json::nlohmann_json)
  target_compile_definitions(avin PRIVATE AVIN_HAVE_LEARNING=1)
endif()
install(TARGETS avin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
