# Google Benchmark programs. find_package(benchmark) is done at the top level.
# Run them from a Release build: timings of a Debug or sanitizer build mean nothing.

# Search layer: our A* (2D grid, SE(2) lattice) against boost::astar_search on the same queries.
# Boost.Graph is header-only; Boost_INCLUDE_DIRS comes from the top-level find_package(Boost).
add_executable(bench_search bench_search.cpp)
target_link_libraries(bench_search PRIVATE avin_search benchmark::benchmark)
target_include_directories(bench_search SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
target_compile_options(bench_search PRIVATE ${AVIN_WARNINGS})

# Data layer: expert-dataset generation throughput (environments/s), one thread and all threads.
add_executable(bench_datasets bench_datasets.cpp)
target_link_libraries(bench_datasets PRIVATE avin_data benchmark::benchmark)
target_compile_options(bench_datasets PRIVATE ${AVIN_WARNINGS})

# Learning layer: VIN / HVIN / AVIN-2D training throughput, batch-1 latency, full-path rollouts and
# inference peak RSS (see docs/PERFORMANCE_learning.md; benchmarks/pytorch_reference.py is the
# PyTorch side of the comparison). Only with LibTorch: it drives the modules directly, so it sees the
# internal headers of src/learning (for this target only) and links Torch itself.
if(TARGET avin_learning)
  add_executable(bench_learning bench_learning.cpp)
  target_link_libraries(bench_learning PRIVATE avin_learning avin_data benchmark::benchmark ${TORCH_LIBRARIES})
  target_include_directories(bench_learning PRIVATE ${PROJECT_SOURCE_DIR}/src/learning)
  target_compile_options(bench_learning PRIVATE ${AVIN_WARNINGS})
  target_compile_definitions(bench_learning PRIVATE AVIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# OMPL layer: one planner query through the Planner API (LatticeAStar, AVINGuidedSearch) on 20
# generated 32 x 32 SE(2) worlds, with and without the evaluation thread that ompl::tools::Benchmark's
# termination condition starts (docs/PERFORMANCE.md).
if(TARGET avin_ompl)
  add_executable(bench_planners bench_planners.cpp)
  target_link_libraries(bench_planners PRIVATE avin_ompl benchmark::benchmark)
  target_compile_options(bench_planners PRIVATE ${AVIN_WARNINGS})
  target_compile_definitions(bench_planners PRIVATE AVIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
