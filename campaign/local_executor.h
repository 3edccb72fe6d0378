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

namespace flowarrest {

struct RunTask {
  std::int64_t run_id = 0;
  std::string hash;
  std::string spec_json;
};

struct RunCompletion {
  enum class Kind {
    kFinished,     // exit 0: out/ holds the result
    kRunFailed,    // exit 1: the dynamics failed; out/ holds the record
    kInterrupted,  // exit 3: stopped on request, checkpoint written
    kCrashed,      // anything else (a signal, bad input, out of memory)
  };
  std::int64_t run_id = 0;
  std::string hash;
  Kind kind = Kind::kCrashed;
  std::string reason;
};

class LocalExecutor {
 public:
  LocalExecutor(std::filesystem::path work_dir, std::string program, int workers);
  ~LocalExecutor();  // stops any worker still running (see stop_all)
  LocalExecutor(const LocalExecutor&) = delete;
  LocalExecutor& operator=(const LocalExecutor&) = delete;

  int workers() const { return workers_; }
  int running() const { return static_cast<int>(children_.size()); }
  bool has_free_slot() const { return running() < workers_; }

  std::filesystem::path run_dir(const std::string& hash) const { return work_dir_ / hash; }
  // Whether out/ already holds a finished result (a manager may die between a worker's end
  // and the database write).
  bool has_result(const std::string& hash) const;

  // Starts a worker and returns its pid; 0 when the run's previous worker still holds its lock.
  pid_t start(const RunTask& task);
  // Reaps the workers that have ended, waiting up to timeout_seconds for the first one.
  std::vector<RunCompletion> wait(double timeout_seconds);
  // SIGTERM to every worker (each checkpoints and exits), then reaps them all.
  std::vector<RunCompletion> stop_all();

 private:
  std::filesystem::path work_dir_;
  std::string program_;
  int workers_;
  std::map<pid_t, RunTask> children_;
};

}  // namespace flowarrest
