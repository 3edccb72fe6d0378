# The cost per particle-step across system sizes, in one process (size_scaling.cc).
add_executable(flowarrest_size_scaling size_scaling.cc)
target_link_libraries(flowarrest_size_scaling PRIVATE flowarrest_engine CLI11::CLI11 fmt::fmt)

# Micro-benchmarks (Google Benchmark): where an engine step spends its time. Not run by ctest.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found (libbenchmark-dev): micro-benchmarks skipped")
  return()
endif()
add_executable(flowarrest_microbench engine_microbench.cc)
target_link_libraries(flowarrest_microbench PRIVATE flowarrest_engine benchmark::benchmark_main)
target_compile_definitions(flowarrest_microbench PRIVATE FLOWARREST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
