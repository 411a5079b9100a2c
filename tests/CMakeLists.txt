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
  endif()
endif()
