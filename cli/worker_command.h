#pragma once
// `flowarrest worker`: what a Slurm array task runs. It reads its line of the array's task
// list, runs those runs one after the other in their directories (resuming any that has a
// checkpoint), and writes worker.json into each. SIGTERM (sent by Slurm before the time
// limit, see SlurmSettings::signal_seconds) makes the running run checkpoint and stop; the
// runs not yet started are left for the next submission.
#include <CLI/CLI.hpp>
#include <string>

namespace flowarrest::cli {

struct WorkerCommandOptions {
  std::string work_dir;
  std::string tasks;
  long index = -1;
};

void add_worker_command(CLI::App& app, WorkerCommandOptions& o);
// 0: every run finished (or failed in its dynamics, which is a result); 3: stopped with runs
// left; 1: a run crashed; 2: bad input.
int worker_command(const WorkerCommandOptions& o);

}  // namespace flowarrest::cli
