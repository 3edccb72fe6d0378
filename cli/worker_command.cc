#include "cli/worker_command.h"
#include "cli/help_text.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <sstream>
#include <unistd.h>
#include <vector>

#include "cli/input_errors.h"
#include "campaign/text_file.h"
#include "campaign/local_executor.h"
#include "campaign/worker_record.h"

namespace flowarrest::cli {

namespace fs = std::filesystem;

void add_worker_command(CLI::App& app, WorkerCommandOptions& o) {
  CLI::App* worker = add_described_subcommand(
      app, "worker", "Run one Slurm array task's runs (called by the sbatch scripts)",
      "Run the runs of one Slurm array task (what the sbatch scripts of `campaign launch "
      "--executor slurm` call; not needed by hand)");
  worker->add_option("--work-dir", o.work_dir, "The campaign's work directory (the run directories)")->required();
  worker->add_option("--tasks", o.tasks, "The array's task list: line i + 1 names the runs of task i")->required();
  worker->add_option("--index", o.index, "The task's index (SLURM_ARRAY_TASK_ID)")->required();
}

namespace {

std::atomic<bool> g_worker_stop{false};

// Later signals change nothing: the running run is already checkpointing.
extern "C" void request_worker_stop(int) { g_worker_stop.store(true); }

std::vector<std::string> task_runs(const WorkerCommandOptions& o) {
  std::ifstream in(o.tasks);
  if (!in) throw std::invalid_argument(fmt::format("{}: cannot open the task list", o.tasks));
  if (o.index < 0) throw std::invalid_argument(fmt::format("worker: --index {}: must be 0 or more", o.index));
  std::string line;
  for (long k = 0; k <= o.index; ++k) {
    if (!std::getline(in, line)) {
      throw std::invalid_argument(fmt::format("{}: field 'index': no task {} (the list has {} tasks)", o.tasks,
                                              o.index, k));
    }
  }
  std::vector<std::string> hashes;
  std::stringstream s(line);
  for (std::string hash; s >> hash;) hashes.push_back(hash);
  return hashes;
}

std::string this_task() {
  const char* job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (job && task) return fmt::format("{}_{}", job, task);
  return fmt::format("pid{}", ::getpid());
}

std::string read_spec(const fs::path& dir) {
  std::string text = read_text(dir / "spec.json").value_or("");
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  return text;
}

// Runs one run to its end, or until asked to stop.
RunCompletion run_one(LocalExecutor& pool, const std::string& hash) {
  const std::string spec = read_spec(pool.run_dir(hash));
  if (spec.empty()) {
    return {0, hash, RunCompletion::Kind::kCrashed, fmt::format("{}: no spec.json", pool.run_dir(hash).string())};
  }
  if (!pool.start_one({0, hash, spec})) {
    return {0, hash, RunCompletion::Kind::kInterrupted, "skipped: another worker holds the run's lock"};
  }
  for (bool stopping = false;;) {
    if (g_worker_stop.load() && !stopping) {
      stopping = true;
      auto done = pool.stop();  // SIGTERM once: the run checkpoints
      if (!done.empty()) return done.front();
    }
    auto done = pool.wait(0.5);
    if (!done.empty()) return done.front();
  }
}

}  // namespace

int worker_command(const WorkerCommandOptions& o) {
  return exit_status_of([&] {
    const std::vector<std::string> hashes = task_runs(o);
    std::signal(SIGTERM, request_worker_stop);
    std::signal(SIGINT, request_worker_stop);
    const std::string task = this_task();
    const char* node_name = std::getenv("SLURMD_NODENAME");
    const std::string node = node_name ? node_name : "";
    const char* restart_count = std::getenv("SLURM_RESTART_COUNT");
    const int restarts = restart_count ? std::atoi(restart_count) : 0;
    LocalExecutor pool(o.work_dir, fs::read_symlink("/proc/self/exe").string(), 1);
    int status = 0;
    for (const std::string& hash : hashes) {
      RunCompletion c{0, hash, RunCompletion::Kind::kFinished, ""};
      if (g_worker_stop.load()) {
        c = {0, hash, RunCompletion::Kind::kInterrupted, "not started: the task was stopped first"};
      } else if (!pool.has_result(hash)) {
        c = run_one(pool, hash);
      }
      write_worker_record(pool.run_dir(hash), {task, c.kind, c.reason, node, restarts});
      std::cout << fmt::format("{} {}: {}{}\n", task, hash,
                               c.kind == RunCompletion::Kind::kFinished    ? "finished"
                               : c.kind == RunCompletion::Kind::kRunFailed ? "run failed (a result)"
                               : c.kind == RunCompletion::Kind::kInterrupted ? "interrupted"
                               : c.kind == RunCompletion::Kind::kNoSpace     ? "stopped: no space left on device"
                                                                            : "crashed",
                               c.reason.empty() ? "" : ": " + c.reason)
                << std::flush;
      if (c.kind == RunCompletion::Kind::kInterrupted) status = std::max(status, 3);
      if (c.kind == RunCompletion::Kind::kCrashed && status != 3) status = 1;
    }
    return status;
  });
}

}  // namespace flowarrest::cli
