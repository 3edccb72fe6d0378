# Campaigns: configs, run identity, results, refinement, the executors (local process pool,
# Slurm arrays) and the manager. The program's subcommands are in cli/.
add_library(flowarrest_campaign
  campaign_config.cc
  campaign_manager.cc
  internal/subprocess.cc
  local_executor.cc
  refinement.cc
  run_identity.cc
  run_results.cc
  slurm_executor.cc
  text_file.cc
  worker_record.cc
)
target_link_libraries(flowarrest_campaign PUBLIC flowarrest_db flowarrest_engine flowarrest_analysis flowarrest_spdlog)
