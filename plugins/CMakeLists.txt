# libavin_planners_plugin.so: this library's planners (registerLibraryPlanners) as a planner plugin
# (include/avin/ompl/plugin.h). Added by the top-level CMakeLists with add_subdirectory(plugins)
# when the OMPL layer is built.
if(TARGET avin_ompl)
  add_library(avin_planners_plugin MODULE avin_planners_plugin.cpp)
  target_link_libraries(avin_planners_plugin PRIVATE avin_ompl)
  target_compile_options(avin_planners_plugin PRIVATE ${AVIN_WARNINGS})
  # Only avin_planner_plugin is exported: hidden visibility for our code, and the symbols of the
  # static AVIN libraries linked into the plugin stay local to it. libompl.so stays shared.
  set_target_properties(avin_planners_plugin PROPERTIES
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    PREFIX "lib" OUTPUT_NAME avin_planners_plugin
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/plugins)
  target_link_options(avin_planners_plugin PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  install(TARGETS avin_planners_plugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/avin_ompl)
endif()
