#pragma once
// worker.json in a run's directory: how the run ended under `flowarrest worker`, and in which
// Slurm array task, so that the manager can tell this task's outcome from an earlier one's.
#include <filesystem>
#include <optional>
#include <string>

#include "campaign/executor.h"

namespace flowarrest {

struct WorkerRecord {
  std::string task;  // "<array job id>_<task index>"
  RunCompletion::Kind kind = RunCompletion::Kind::kCrashed;
  std::string reason;
};

// Written atomically; read as nothing when missing or unreadable (the manager then asks Slurm).
void write_worker_record(const std::filesystem::path& run_dir, const WorkerRecord& record);
std::optional<WorkerRecord> read_worker_record(const std::filesystem::path& run_dir);

}  // namespace flowarrest
