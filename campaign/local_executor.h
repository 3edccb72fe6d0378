#pragma once
// LocalExecutor: a pool of worker processes on this machine, each running one single-threaded
// simulation (`flowarrest run`) at a time in its own directory under the campaign's work
// directory. Workers never touch the database: the manager reads their result files.
//
// Each run directory holds spec.json, log.txt, out/ (or out.partial/ with a checkpoint while
// it is unfinished) and a lock file that a worker holds (flock) for as long as it lives. Workers
// die with the manager (PR_SET_PDEATHSIG sends them SIGTERM, so they checkpoint first); a new
// manager waits for a run's lock before starting it again, so a run never has two workers.
#include <filesystem>
#include <map>
#include <string>
#include <sys/types.h>
#include <vector>

#include "campaign/executor.h"

namespace flowarrest {

class LocalExecutor final : public Executor {
 public:
  LocalExecutor(std::filesystem::path work_dir, std::string program, int workers);
  ~LocalExecutor() override;  // stops any worker still running (see stop)
  LocalExecutor(const LocalExecutor&) = delete;
  LocalExecutor& operator=(const LocalExecutor&) = delete;

  int workers() const { return workers_; }
  int running() const override { return static_cast<int>(children_.size()); }
  bool has_free_slot() const { return running() < workers_; }
  std::size_t free_slots() const override { return has_free_slot() ? static_cast<std::size_t>(workers_ - running()) : 0; }

  // Starts workers on the queued runs while slots are free, skipping a run whose previous
  // worker still holds its lock.
  std::vector<StartedRun> start(const std::vector<RunTask>& queued) override;
  // Starts one worker and returns its pid; 0 when the run's previous worker still holds its lock.
  pid_t start_one(const RunTask& task);
  // Reaps the workers that have ended, waiting up to timeout_seconds for the first one.
  std::vector<RunCompletion> wait(double timeout_seconds) override;
  // SIGTERM to every worker (each checkpoints and exits), then reaps them all.
  std::vector<RunCompletion> stop() override;
  // A process pool outlives no manager: every run left running is requeued.
  bool adopts(std::int64_t, const std::string&, std::int64_t) const override { return false; }

 private:
  std::string program_;
  int workers_;
  std::string host_;
  std::map<pid_t, RunTask> children_;
  bool stopping_ = false;  // stop() has sent its SIGTERMs
};

}  // namespace flowarrest
