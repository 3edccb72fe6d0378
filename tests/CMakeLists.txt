add_executable(flowarrest_tests
  box_test.cc
  campaign_test.cc
  checkpoint_test.cc
  cli_test.cc
  collision_test.cc
  contact_forces_test.cc
  conservation_test.cc
  critical_values_test.cc
  line_fit_test.cc
  determinism_test.cc
  fabric_test.cc
  flow_scaling_test.cc
  lammps_io_test.cc
  lammps_parity_test.cc
  neighbor_list_test.cc
  outcome_test.cc
  random_start_test.cc
  refinement_test.cc
  report_figures_test.cc
  report_test.cc
  run_config_test.cc
  shear_test.cc
  steady_state_test.cc
  store_disk_test.cc
  store_test.cc
  stress_control_test.cc
  stress_runs_test.cc
)
target_link_libraries(flowarrest_tests PRIVATE flowarrest_campaign flowarrest_engine flowarrest_db flowarrest_reports SQLiteCpp GTest::gtest_main)
target_compile_definitions(flowarrest_tests PRIVATE
  FLOWARREST_BINARY="$<TARGET_FILE:flowarrest>"
  FLOWARREST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(flowarrest_tests flowarrest)
include(GoogleTest)
gtest_discover_tests(flowarrest_tests DISCOVERY_TIMEOUT 60)
