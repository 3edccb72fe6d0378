add_executable(flowarrest_tests
  analyze_lammps_cli_test.cc
  box_test.cc
  campaign_bookkeeping_test.cc
  campaign_chaos_test.cc
  campaign_paths_test.cc
  campaign_disk_full_test.cc
  campaign_test.cc
  checkpoint_test.cc
  checkpoint_fuzz_test.cc
  cli_test.cc
  collision_test.cc
  config_fuzz_test.cc
  contact_forces_test.cc
  conservation_test.cc
  database_refusal_test.cc
  dump_command_test.cc
  dump_test.cc
  data_file_fuzz_test.cc
  determinism_test.cc
  fabric_test.cc
  finite_size_table_test.cc
  html_page_test.cc
  hysteresis_table_test.cc
  flow_scaling_test.cc
  lammps_io_test.cc
  lammps_log_fuzz_test.cc
  lammps_log_test.cc
  lammps_parity_test.cc
  neighbor_list_test.cc
  outcome_test.cc
  path_reports_test.cc
  query_filter_test.cc
  random_start_test.cc
  reference_comparison_test.cc
  refinement_test.cc
  replicate_test.cc
  report_figures_test.cc
  report_test.cc
  run_config_test.cc
  run_judge_test.cc
  run_results_test.cc
  run_start_test.cc
  shear_test.cc
  size_scaling_cli_test.cc
  start_cli_test.cc
  steady_state_test.cc
  stress_schedule_test.cc
  store_disk_test.cc
  store_critical_values_test.cc
  store_done_runs_test.cc
  store_refinement_points_test.cc
  store_test.cc
  stress_control_test.cc
  stress_runs_test.cc
  thermo_samples_test.cc
)
target_link_libraries(flowarrest_tests PRIVATE flowarrest_campaign flowarrest_engine flowarrest_engine_testing flowarrest_db flowarrest_reports SQLiteCpp GTest::gtest_main)
target_compile_definitions(flowarrest_tests PRIVATE
  FLOWARREST_BINARY="$<TARGET_FILE:flowarrest>"
  FLOWARREST_SIZE_SCALING_BINARY="$<TARGET_FILE:flowarrest_size_scaling>"
  FLOWARREST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(flowarrest_tests flowarrest flowarrest_size_scaling)
include(GoogleTest)
gtest_discover_tests(flowarrest_tests DISCOVERY_TIMEOUT 60)

# Campaigns through a real single-node Slurm cluster, started before these tests and stopped
# by PID after them (scripts/slurm-cluster.sh). Its MaxArraySize is 3, so that a round of
# four tasks has to be split into two arrays. Without Slurm installed they are skipped with
# a message (exit 77); scripts/test.sh installs it.
set(FLOWARREST_SLURM_SCRATCH ${CMAKE_BINARY_DIR}/slurm-tests)
# flowarrest_slurm_cluster(SUFFIX CTLD_PORT SLURMD_PORT NODES EXTRA_CONF CASE...): a private
# cluster in BUILD/slurm-clusterSUFFIX, up before its cases (fixture slurm_clusterSUFFIX) and
# down by PID after them, and the cases of slurm_campaign_test.sh that run on it.
function(flowarrest_slurm_cluster suffix ctld_port slurmd_port nodes extra_conf)
  set(base ${CMAKE_BINARY_DIR}/slurm-cluster${suffix})
  set(fixture slurm_cluster${suffix})
  add_test(NAME slurm.cluster${suffix}_up
           COMMAND sh -c "command -v slurmctld >/dev/null || { echo 'SKIP: Slurm is not installed'; exit 77; }; \
                          '${PROJECT_SOURCE_DIR}/scripts/slurm-cluster.sh' down '${base}'; \
                          export SLURM_EXTRA_CONF='${extra_conf}'; \
                          exec '${PROJECT_SOURCE_DIR}/scripts/slurm-cluster.sh' up '${base}' ${ctld_port} ${slurmd_port} ${nodes}")
  add_test(NAME slurm.cluster${suffix}_down COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm-cluster.sh down ${base})
  set_tests_properties(slurm.cluster${suffix}_up PROPERTIES FIXTURES_SETUP ${fixture} SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm)
  set_tests_properties(slurm.cluster${suffix}_down PROPERTIES FIXTURES_CLEANUP ${fixture} RESOURCE_LOCK slurm)
  foreach(case ${ARGN})
    add_test(NAME slurm.${case}
             COMMAND ${PROJECT_SOURCE_DIR}/tests/slurm/slurm_campaign_test.sh ${case} $<TARGET_FILE:flowarrest>
                     ${FLOWARREST_SLURM_SCRATCH})
    set_tests_properties(slurm.${case} PROPERTIES FIXTURES_REQUIRED ${fixture} SKIP_RETURN_CODE 77
                         RESOURCE_LOCK slurm TIMEOUT 600 ENVIRONMENT SLURM_CONF=${base}/etc/slurm.conf)
  endforeach()
endfunction()
flowarrest_slurm_cluster("" 16917 16918 1 MaxArraySize=3 end-to-end detached time-limit failed-task paths)
# The same on three slurmd nodes of this one host, on ports of their own: a cluster to spread
# tasks over and to lose a node of.
flowarrest_slurm_cluster(3 16927 16928 3 "" spread lost-node)
add_test(NAME slurm.bad-input
         COMMAND ${PROJECT_SOURCE_DIR}/tests/slurm/slurm_campaign_test.sh bad-input $<TARGET_FILE:flowarrest>
                 ${FLOWARREST_SLURM_SCRATCH})

# The repository explains itself: no file tracked by git cites a document outside it, and every
# docs/ page cited exists (docs/README.md). Skipped with a message (exit 77) outside a git checkout.
add_test(NAME docs.no_outside_citations
         COMMAND ${PROJECT_SOURCE_DIR}/tests/docs_citations_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.no_outside_citations PROPERTIES SKIP_RETURN_CODE 77)

# The installed copy works on its own (cmake --install into a temporary prefix).
add_test(NAME install.prefix COMMAND ${PROJECT_SOURCE_DIR}/tests/install/install_test.sh ${PROJECT_BINARY_DIR})

# The packages (label `package`: scripts/test.sh runs them after the rest). The .deb is
# installed with dpkg and removed again (root only); the static build compiles for minutes.
add_test(NAME package.deb COMMAND ${PROJECT_SOURCE_DIR}/tests/install/deb_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME package.static
         COMMAND ${PROJECT_SOURCE_DIR}/tests/install/static_build_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(package.deb package.static PROPERTIES LABELS package SKIP_RETURN_CODE 77 RESOURCE_LOCK package)
set_tests_properties(package.static PROPERTIES TIMEOUT 3600)

# scripts/setup.sh on a system without dpkg and apt: names what is missing, tries no apt.
add_test(NAME setup.without_apt COMMAND ${PROJECT_SOURCE_DIR}/tests/install/setup_without_apt_test.sh ${PROJECT_SOURCE_DIR})

# report all's index.html in a real browser (headless Chromium; skipped without it).
add_test(NAME report.browser COMMAND ${PROJECT_SOURCE_DIR}/tests/report/browser_test.sh $<TARGET_FILE:flowarrest>
                                     ${PROJECT_SOURCE_DIR})
set_tests_properties(report.browser PROPERTIES SKIP_RETURN_CODE 77)
