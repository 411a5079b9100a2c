# libFuzzer targets for the Torch-free parsers (-DAVIN_FUZZ=ON, clang only; see scripts/fuzz.sh).
#
# The root CMakeLists.txt adds this folder before it looks up the dependencies and before it adds
# src/, so that this file can, like AVIN_SANITIZE:
#   - switch off the LibTorch and OMPL layers, the tests and the benchmarks (only avin_grid,
#     avin_search, avin_data and the avin tool are built: none of them links Torch or OMPL), and
#   - instrument everything the root adds after it (the layers in src/) with
#     -fsanitize=fuzzer-no-link,address,undefined (coverage for libFuzzer, ASan, UBSan).
# The fuzz targets themselves are built with -fsanitize=fuzzer,address,undefined (libFuzzer's main).
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DAVIN_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz --target avin_fuzzers

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "AVIN_FUZZ=ON needs clang and libFuzzer (Debian: clang libclang-rt-14-dev); "
                      "configure a fresh build directory with CC=clang CXX=clang++")
endif()

foreach(layer AVIN_BUILD_LEARNING AVIN_BUILD_OMPL AVIN_BUILD_TESTS AVIN_BUILD_BENCHMARKS)
  set(${layer} OFF PARENT_SCOPE)
endforeach()

# -fno-sanitize-recover: every UBSan report aborts, so libFuzzer records it as a crash.
# _GLIBCXX_ASSERTIONS: bounds checks in std::vector/string/string_view operator[] (ASan does not
# see an index past size() but within capacity()).
set(AVIN_FUZZ_COMMON_FLAGS -fno-sanitize-recover=all -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS)

# The libraries (everything the root adds from here on inherits the root's directory options).
set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY COMPILE_OPTIONS
             -fsanitize=fuzzer-no-link,address,undefined ${AVIN_FUZZ_COMMON_FLAGS})
set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY LINK_OPTIONS -fsanitize=address,undefined)

add_custom_target(avin_fuzzers)

# avin_fuzzer(<name> <sources...> [LIBS <libraries...>])
function(avin_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${F_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/include" "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined ${AVIN_FUZZ_COMMON_FLAGS} ${AVIN_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  if(F_LIBS)
    # The layer targets are defined later (src/); names are resolved at generate time.
    target_link_libraries(${name} PRIVATE ${F_LIBS})
  endif()
  add_dependencies(avin_fuzzers ${name})
endfunction()

# The cfg reader belongs to the OMPL layer library, but its source needs no OMPL header: it is
# compiled straight into its target (with avin_grid for the shared input-file helpers).
avin_fuzzer(fuzz_benchmark_config fuzz_benchmark_config.cpp "${PROJECT_SOURCE_DIR}/src/ompl/benchmark_config.cpp"
            LIBS avin_grid)
avin_fuzzer(fuzz_map_server fuzz_map_server.cpp LIBS avin_grid)
avin_fuzzer(fuzz_pgm fuzz_image_map.cpp LIBS avin_grid)
avin_fuzzer(fuzz_png fuzz_image_map.cpp LIBS avin_grid)
avin_fuzzer(fuzz_movingai_map fuzz_movingai_map.cpp LIBS avin_grid)
avin_fuzzer(fuzz_movingai_scen fuzz_movingai_scen.cpp LIBS avin_grid)
avin_fuzzer(fuzz_footprint fuzz_footprint.cpp LIBS avin_grid)
avin_fuzzer(fuzz_dataset fuzz_dataset.cpp LIBS avin_data)

# The Torch-free parts of the learning layer are compiled straight into their targets, as the cfg
# reader above: the model archive check, the value calibration and the model card readers.
avin_fuzzer(fuzz_model_archive fuzz_model_archive.cpp "${PROJECT_SOURCE_DIR}/src/learning/archive_check.cpp"
            LIBS avin_data)
avin_fuzzer(fuzz_calibration fuzz_calibration.cpp "${PROJECT_SOURCE_DIR}/src/learning/value_calibration.cpp"
            LIBS avin_grid)  # nlohmann_json is header-only, in /usr/include
avin_fuzzer(fuzz_model_card fuzz_model_card.cpp "${PROJECT_SOURCE_DIR}/src/learning/model_card.cpp"
            LIBS avin_grid)  # nlohmann_json is header-only, in /usr/include
