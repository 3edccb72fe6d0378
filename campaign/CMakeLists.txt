# The default run, compiled in so that `flowarrest run` works with no file at hand.
file(READ ${PROJECT_SOURCE_DIR}/configs/demo.json FLOWARREST_DEMO_CONFIG)
configure_file(demo_config.h.in ${PROJECT_BINARY_DIR}/generated/campaign/demo_config.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/demo.json)

# Campaign logic without I/O (critical values, refinement), shared by the program and the tests.
add_library(flowarrest_campaign_core
  refinement.cc
)
target_link_libraries(flowarrest_campaign_core PUBLIC flowarrest_db flowarrest_engine flowarrest_analysis)

# Campaigns: configs, run identity, the executors (local process pool, Slurm arrays), the
# manager and the commands.
add_library(flowarrest_campaign
  campaign_command.cc
  campaign_config.cc
  campaign_manager.cc
  internal/text_file.cc
  internal/subprocess.cc
  local_executor.cc
  query_command.cc
  report_command.cc
  run_identity.cc
  run_results.cc
  slurm_executor.cc
  table_format.cc
  worker_command.cc
  worker_record.cc
)
target_link_libraries(flowarrest_campaign PUBLIC flowarrest_campaign_core flowarrest_reports CLI11::CLI11 spdlog::spdlog)

add_executable(flowarrest main.cc dump_command.cc run_command.cc progress.cc start_command.cc analyze_lammps_command.cc
  judgement_text.cc)
target_link_libraries(flowarrest PRIVATE flowarrest_campaign flowarrest_engine CLI11::CLI11 spdlog::spdlog)
