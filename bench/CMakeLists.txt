# The cost per particle-step across system sizes, in one process (size_scaling.cc).
add_executable(flowarrest_size_scaling size_scaling.cc)
target_link_libraries(flowarrest_size_scaling PRIVATE flowarrest_engine CLI11::CLI11 flowarrest_fmt)

# The campaign manager's own costs (planning, status, query, bookkeeping) at 10^3 to 10^5 runs,
# with an executor that completes runs instantly (campaign_load.cc).
add_executable(flowarrest_campaign_load campaign_load.cc)
target_link_libraries(flowarrest_campaign_load PRIVATE flowarrest_campaign CLI11::CLI11 flowarrest_fmt flowarrest_spdlog)
target_compile_definitions(flowarrest_campaign_load PRIVATE FLOWARREST_BINARY="$<TARGET_FILE:flowarrest>")
add_dependencies(flowarrest_campaign_load flowarrest)

# The sequential designs for x_c (analysis/design.h) compared on synthetic boundaries, runs to
# the target and coverage per transition width (design_study.cc).
add_executable(flowarrest_design_study design_study.cc)
target_link_libraries(flowarrest_design_study PRIVATE flowarrest_analysis CLI11::CLI11 flowarrest_fmt)

# What a finished campaign's design paid for mu_c's precision: its runs replayed in the order
# the design chose them, particle-steps to a 95% half-width (precision_cost.cc).
add_executable(flowarrest_precision_cost precision_cost.cc)
target_link_libraries(flowarrest_precision_cost PRIVATE flowarrest_analysis flowarrest_db CLI11::CLI11 flowarrest_fmt)

# Micro-benchmarks (Google Benchmark): where an engine step spends its time. Not run by ctest.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found (libbenchmark-dev): micro-benchmarks skipped")
  return()
endif()
add_executable(flowarrest_microbench engine_microbench.cc)
target_link_libraries(flowarrest_microbench PRIVATE flowarrest_engine flowarrest_engine_testing benchmark::benchmark_main)
target_compile_definitions(flowarrest_microbench PRIVATE FLOWARREST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
