#pragma once
// SlurmExecutor: runs a campaign's runs as Slurm job arrays. Each array task runs
// `flowarrest worker` on a few runs in their directories under the campaign's work directory
// (which the nodes must see); the manager polls squeue and reads the runs' result files, so
// the database stays on the manager's disk and only the manager writes it.
//
// Files, under WORK/slurm/: settings.json (how to submit, for a later `campaign sync`),
// arrays/<name>.tasks (one line per task: its runs' hashes) and <name>.sbatch (the script),
// jobs/<job id>.json (what an array job holds, until every task of it has been collected) and
// logs/<job id>_<task>.out. Each run directory gets worker.json from the worker: how the run
// ended and in which task.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "campaign/executor.h"

namespace flowarrest {

class SlurmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SlurmSettings {
  std::string partition;   // empty: the cluster's default
  std::string time_limit;  // sbatch --time (e.g. HH:MM:SS); empty: the partition's default
  int array_max = 0;       // tasks of one array running at once (%K); 0: no limit
  int runs_per_task = 1;   // runs one task does one after the other
  std::vector<std::string> sbatch_args;  // passed to sbatch as they are
  int signal_seconds = 120;  // SIGTERM this long before the time limit: the runs checkpoint
  std::string program;       // the flowarrest binary, as the nodes reach it
  std::string job_name = "flowarrest";
};

// The settings a launch stored in the work directory; throws SlurmError naming the file.
SlurmSettings load_slurm_settings(const std::filesystem::path& work_dir);
void save_slurm_settings(const std::filesystem::path& work_dir, const SlurmSettings& s);
bool has_slurm_settings(const std::filesystem::path& work_dir);

// Whether sbatch can be started from PATH, checked before a launch writes anything.
bool sbatch_on_path();

// Queued and running array tasks of the campaign's jobs, as squeue shows them.
struct SlurmQueueCounts {
  long pending = 0, running = 0, other = 0;
};

class SlurmExecutor final : public Executor {
 public:
  // Reads the job records an earlier manager left, so that their tasks are collected too.
  SlurmExecutor(std::filesystem::path work_dir, SlurmSettings settings);

  // Submits every queued run, runs_per_task to a task, in as many arrays as MaxArraySize
  // needs. Throws SlurmError with sbatch's message when it fails.
  std::vector<StartedRun> start(const std::vector<RunTask>& queued) override;
  std::size_t free_slots() const override { return std::numeric_limits<std::size_t>::max(); }
  // Sleeps up to timeout_seconds (while anything is submitted), then polls squeue once.
  std::vector<RunCompletion> wait(double timeout_seconds) override;
  // Drops the records of the jobs whose every task has been collected.
  void recorded() override;
  int running() const override;
  std::vector<RunCompletion> stop() override { return {}; }  // tasks keep running
  bool adopts(std::int64_t run_id, const std::string& host, std::int64_t pid) const override;

  SlurmQueueCounts queue_counts() const;
  std::vector<std::int64_t> job_ids() const;

 private:
  struct Job {
    std::int64_t id = 0;
    std::vector<std::vector<std::string>> tasks;  // hashes
    std::vector<std::vector<std::int64_t>> run_ids;
    std::set<std::size_t> collected;  // tasks reported by this manager
  };
  std::int64_t submit_array(const std::string& name, const std::vector<std::vector<const RunTask*>>& tasks);
  std::vector<RunCompletion> collect(const Job& job, std::size_t task) const;
  RunCompletion settle(const Job& job, std::size_t task, std::int64_t run_id, const std::string& hash) const;
  int max_array_size() const;
  std::filesystem::path slurm_dir() const { return work_dir() / "slurm"; }
  void save_job(const Job& job) const;

  SlurmSettings settings_;
  std::map<std::int64_t, Job> jobs_;
  mutable int max_array_size_ = 0;
};

}  // namespace flowarrest
