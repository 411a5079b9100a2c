# Few executables on purpose: every process that links LibTorch pays ~0.6 s to start.
include(GoogleTest)

# Torch-free layers (grid, search, data): also built and run under ASan+UBSan by the test command.
file(GLOB core_test_srcs CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/grid/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/search/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/data/*.cpp)
add_executable(avin_core_tests ${core_test_srcs})
target_link_libraries(avin_core_tests PRIVATE avin_data GTest::gtest GTest::gtest_main)
target_compile_options(avin_core_tests PRIVATE ${AVIN_WARNINGS})
target_compile_definitions(avin_core_tests PRIVATE
  AVIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AVIN_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
gtest_discover_tests(avin_core_tests DISCOVERY_TIMEOUT 60)

if(TARGET avin_learning)
  file(GLOB learning_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/learning/*.cpp)
  if(learning_test_srcs)
    add_executable(avin_learning_tests ${learning_test_srcs})
    target_link_libraries(avin_learning_tests PRIVATE avin_learning ${TORCH_LIBRARIES} GTest::gtest GTest::gtest_main)
    target_include_directories(avin_learning_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/learning)
    target_compile_definitions(avin_learning_tests PRIVATE AVIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # One process for the whole learning suite: discovery would start a 0.6 s process per test.
    add_test(NAME avin_learning_tests COMMAND avin_learning_tests)
    set_tests_properties(avin_learning_tests PROPERTIES TIMEOUT 900)
  endif()
endif()

if(TARGET avin_ompl)
  file(GLOB ompl_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ompl/*.cpp)
  if(ompl_test_srcs)
    add_executable(avin_ompl_tests ${ompl_test_srcs})
    target_link_libraries(avin_ompl_tests PRIVATE avin_ompl fcl GTest::gtest GTest::gtest_main)
    target_compile_definitions(avin_ompl_tests PRIVATE AVIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # One process: the OMPL layer links LibTorch (0.6 s start-up per process).
    add_test(NAME avin_ompl_tests COMMAND avin_ompl_tests)
    set_tests_properties(avin_ompl_tests PROPERTIES TIMEOUT 900)
    # Fixture plugins for the plugin-loading tests (one source, different build-time variants).
    function(avin_test_plugin name macro)
      add_library(${name} MODULE ${CMAKE_CURRENT_SOURCE_DIR}/ompl/plugin_fixture/straightline_plugin.cpp)
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include)
      target_link_libraries(${name} PRIVATE avin_ompl_deps)
      target_compile_definitions(${name} PRIVATE ${ARGN})
      set_target_properties(${name} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugin_fixture)
      add_dependencies(avin_ompl_tests ${name})
      target_compile_definitions(avin_ompl_tests PRIVATE ${macro}="$<TARGET_FILE:${name}>")
    endfunction()
    avin_test_plugin(avin_test_plugin_straightline AVIN_TEST_PLUGIN_STRAIGHTLINE)
    avin_test_plugin(avin_test_plugin_wrong_abi AVIN_TEST_PLUGIN_WRONG_ABI AVIN_PLUGIN_BUILD_ABI_VERSION=999)
    avin_test_plugin(avin_test_plugin_wrong_ompl AVIN_TEST_PLUGIN_WRONG_OMPL AVIN_PLUGIN_BUILD_OMPL_VERSION_VALUE=1004002)
    avin_test_plugin(avin_test_plugin_no_entry AVIN_TEST_PLUGIN_NO_ENTRY AVIN_FIXTURE_NO_ENTRY)
    avin_test_plugin(avin_test_plugin_duplicate AVIN_TEST_PLUGIN_DUPLICATE AVIN_FIXTURE_DUPLICATE)
    avin_test_plugin(avin_test_plugin_unresolved AVIN_TEST_PLUGIN_UNRESOLVED AVIN_FIXTURE_UNRESOLVED)
    if(TARGET avin_planners_plugin)
      add_dependencies(avin_ompl_tests avin_planners_plugin)
      target_compile_definitions(avin_ompl_tests PRIVATE AVIN_PLANNERS_PLUGIN="$<TARGET_FILE:avin_planners_plugin>")
    endif()
  endif()
endif()

# The learning-curve plotter (scripts/plot_training.py): good and hostile histories.
find_program(AVIN_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(AVIN_SYSTEM_PYTHON)
  execute_process(COMMAND ${AVIN_SYSTEM_PYTHON} -c "import matplotlib" RESULT_VARIABLE avin_no_matplotlib
                  OUTPUT_QUIET ERROR_QUIET)
endif()
if(AVIN_SYSTEM_PYTHON AND avin_no_matplotlib EQUAL 0)
  add_test(NAME plot_training_script
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_training.sh ${PROJECT_SOURCE_DIR}/scripts/plot_training.py)
else()
  message(STATUS "plot_training_script test skipped: /usr/bin/python3 with matplotlib not found")
endif()

# The per-task analysis (scripts/success_by_detour.py, standard library only): good and hostile files.
find_program(AVIN_PYTHON3 NAMES python3)
if(AVIN_PYTHON3)
  add_test(NAME success_by_detour_script
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_success_by_detour.sh
                   ${PROJECT_SOURCE_DIR}/scripts/success_by_detour.py ${AVIN_PYTHON3})
else()
  message(STATUS "success_by_detour_script test skipped: python3 not found")
endif()

# Hostile-input reproducers for the command-line tools (each must exit 2 naming its input).
find_program(AVIN_REPRO_PYTHON NAMES python3)
if(TARGET avin_learning AND TARGET avin_benchmark AND AVIN_REPRO_PYTHON)
  add_test(NAME cli_hostile_inputs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_cli_hostile.sh $<TARGET_FILE:avin>
                   $<TARGET_FILE:avin_benchmark> ${PROJECT_SOURCE_DIR} ${AVIN_REPRO_PYTHON})
  set_tests_properties(cli_hostile_inputs PROPERTIES TIMEOUT 300)
endif()
