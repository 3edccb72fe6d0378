#pragma once
// `flowarrest campaign launch|resume|status|sync` (dump and restore: dump_command.h).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "db/store.h"

namespace flowarrest::cli {

struct CampaignCommandOptions {
  std::string config_path;
  std::string db_path;
  std::string campaign;  // name; may be omitted when the database holds one campaign
  int workers = 0;
  bool quiet = false;
  // Slurm (launch --executor slurm; resume and sync reuse what launch stored).
  std::string executor = "local";
  std::string partition, time_limit;
  int array_max = 0, runs_per_task = 1, term_before = 120;
  std::vector<std::string> sbatch_args;
  std::string worker_program;  // empty: this binary
  double poll_seconds = 10;
  bool detach = false;
  bool check = false;  // launch: validate and take each size's first steps; touch nothing
};

// A campaign's id by name, or the only campaign when name is empty; throws db::StoreError
// (naming db_path) for an unknown name, an empty database, or several campaigns and no name.
std::int64_t resolve_campaign(const db::Store& store, const std::string& db_path, const std::string& name);

// Each returns the process exit status: 0 done, 2 bad input, 3 interrupted (resume later).
void add_campaign_commands(CLI::App& app, CampaignCommandOptions& options);
int campaign_launch(const CampaignCommandOptions& o);
int campaign_resume(const CampaignCommandOptions& o);
int campaign_status(const CampaignCommandOptions& o);
int campaign_sync(const CampaignCommandOptions& o);

}  // namespace flowarrest::cli
