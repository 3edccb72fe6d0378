#pragma once
// worker.json in a run's directory: how the run ended under `flowarrest worker`, in which
// Slurm array task and on which node, and how often Slurm had requeued that task, so that the
// manager can tell this task's outcome from an earlier one's. A record written before the node
// and the restart count were kept reads "" and 0 there.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "campaign/executor.h"

namespace flowarrest {

struct WorkerRecord {
  std::string task;  // "<array job id>_<task index>"
  RunCompletion::Kind kind = RunCompletion::Kind::kCrashed;
  std::string reason;
  std::string node;  // SLURMD_NODENAME: the node the task ran on ("" outside Slurm)
  int restarts = 0;  // SLURM_RESTART_COUNT: how often Slurm requeued the task before this run
};

// Written atomically; read as nothing when missing or unreadable (the manager then asks Slurm).
void write_worker_record(const std::filesystem::path& run_dir, const WorkerRecord& record);
std::optional<WorkerRecord> read_worker_record(const std::filesystem::path& run_dir);

// Where a campaign's runs ran, from their worker.json: the runs a node ran (by name, "" for
// outside Slurm), and how many ran in a task Slurm had requeued.
struct NodeTally {
  std::map<std::string, int> runs_by_node;
  int requeued = 0;
};
NodeTally tally_nodes(const std::filesystem::path& work_dir, const std::vector<std::string>& hashes);

}  // namespace flowarrest
