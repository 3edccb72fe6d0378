# Campaign logic without I/O (critical values, refinement), shared by the program and the tests.
add_library(flowarrest_campaign_core
  refinement.cc
)
target_link_libraries(flowarrest_campaign_core PUBLIC flowarrest_db flowarrest_engine flowarrest_analysis)

# Campaigns: configs, run identity, results, the executors (local process pool, Slurm arrays)
# and the manager. The program's subcommands are in cli/.
add_library(flowarrest_campaign
  campaign_config.cc
  campaign_manager.cc
  internal/subprocess.cc
  local_executor.cc
  run_identity.cc
  run_results.cc
  slurm_executor.cc
  text_file.cc
  worker_record.cc
)
target_link_libraries(flowarrest_campaign PUBLIC flowarrest_campaign_core spdlog::spdlog)
