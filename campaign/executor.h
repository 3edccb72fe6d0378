#pragma once
// Executor: where a campaign's runs execute. The manager hands it queued runs and collects
// their completions; it never learns how they ran. Two implementations: LocalExecutor (a
// process pool on this machine) and SlurmExecutor (job arrays on a cluster). Neither touches
// the database; both leave each run's files in its directory under the campaign's work
// directory: spec.json, out/ (the result) or out.partial/ (a checkpoint).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace flowarrest {

struct RunTask {
  std::int64_t run_id = 0;
  std::string hash;
  std::string spec_json;
};

// Where a run went, for the database's running state: a host and a process id, or "slurm"
// and the array job's id.
struct StartedRun {
  std::int64_t run_id = 0;
  std::string host;
  std::int64_t pid = 0;
};

struct RunCompletion {
  enum class Kind {
    kFinished,     // exit 0: out/ holds the result
    kRunFailed,    // exit 1: the dynamics failed; out/ holds the record
    kInterrupted,  // stopped on request or by a time limit, checkpoint written: resume it
    kCrashed,      // anything else (a signal, bad input, out of memory, a lost node)
    kNoSpace,      // exit 4: the disk is full; the run keeps its last checkpoint, and is not to blame
  };
  std::int64_t run_id = 0;
  std::string hash;
  Kind kind = Kind::kCrashed;
  std::string reason;
};

class Executor {
 public:
  virtual ~Executor() = default;

  // How many more runs start() could take now.
  virtual std::size_t free_slots() const = 0;
  // Takes as many of the queued runs as it can start now; returns those it took.
  virtual std::vector<StartedRun> start(const std::vector<RunTask>& queued) = 0;
  // Completions since the last call, waiting up to timeout_seconds for the first.
  virtual std::vector<RunCompletion> wait(double timeout_seconds) = 0;
  // The manager has recorded every completion wait() returned so far (an executor that keeps
  // state on disk may drop it now).
  virtual void recorded() {}
  virtual int running() const = 0;
  // The manager is stopping: what has ended by now. The local pool stops its workers (they
  // checkpoint); Slurm tasks keep running, for a later manager to collect.
  virtual std::vector<RunCompletion> stop() = 0;
  // Of the runs an earlier manager left running, those this executor will report on; the
  // others are lost and go back to the queue.
  virtual bool adopts(std::int64_t run_id, const std::string& host, std::int64_t pid) const = 0;

  // Whether out/ already holds a finished result (a manager may die between a run's end and
  // the database write).
  bool has_result(const std::string& hash) const;
  std::filesystem::path run_dir(const std::string& hash) const { return work_dir_ / hash; }
  const std::filesystem::path& work_dir() const { return work_dir_; }

 protected:
  explicit Executor(std::filesystem::path work_dir) : work_dir_(std::move(work_dir)) {}

 private:
  std::filesystem::path work_dir_;
};

}  // namespace flowarrest
