#pragma once
// The campaign manager: plans the sweep's runs into the database, keeps the worker pool busy,
// records every result in short transactions, refines each flow/arrest bracket, and finishes
// with the critical values. Only this process writes the database.
#include <atomic>
#include <filesystem>
#include <string>

#include "campaign/campaign_config.h"
#include "db/store.h"

namespace flowarrest {

struct CampaignOptions {
  int workers = 0;                // 0: the config's, or one per core
  bool show_progress = true;      // a live bar on a terminal, log lines otherwise
  const std::atomic<bool>* stop_requested = nullptr;
  std::string program;            // the flowarrest binary the workers run
};

struct CampaignOutcome {
  bool interrupted = false;  // stopped on request, or on its own; resume picks up from here
  std::string stopped_by;    // why it stopped on its own (the disk is full); empty otherwise
  long runs_done = 0, runs_failed = 0;
  // How busy the pool kept the machine: the workers' CPU time against workers x wall time,
  // and the manager's own CPU time (database writes, spawning, polling), which is the
  // campaign's overhead.
  int workers = 0;
  double wall_seconds = 0, worker_cpu_seconds = 0, manager_cpu_seconds = 0;
};

// Where a database's run directories live: next to it, on the manager's disk.
std::filesystem::path campaign_work_dir(const std::string& db_path);

// Adds the initial grid (idempotent: runs already present are reused) and returns the
// campaign's id. A campaign of protocol paths (config.parents) needs the runs' work directory,
// where its parents' output directories are, and plans only the runs whose parent is done with
// the outcome asked for: a later launch adds the others once theirs are. Throws ConfigError
// when the parents' campaign is not in the database.
std::int64_t plan_campaign(db::Store& store, const CampaignConfig& config,
                           const std::filesystem::path& work_dir = {});

CampaignOutcome run_campaign(db::Store& store, std::int64_t campaign_id, const CampaignConfig& config,
                             const std::filesystem::path& work_dir, const CampaignOptions& options);

// The same with any executor, polling it every poll_seconds (critical values at the end).
class Executor;
CampaignOutcome run_campaign_with(Executor& executor, db::Store& store, std::int64_t campaign_id,
                                  const CampaignConfig& config, const CampaignOptions& options, double poll_seconds);

// One round without waiting, for a detached campaign: records what has finished, refines
// each boundary whose runs are all done, submits what is queued and updates the critical
// values.
// Returns whether the campaign is complete. Safe to repeat: nothing is recorded twice.
bool sync_campaign(Executor& executor, db::Store& store, std::int64_t campaign_id, const CampaignConfig& config,
                   const CampaignOptions& options);

// Recomputes and stores the critical values from the state points.
void update_critical_values(db::Store& store, std::int64_t campaign_id);

}  // namespace flowarrest
