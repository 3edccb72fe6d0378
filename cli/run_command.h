#pragma once
// `flowarrest run`: one simulation from a JSON config to an output directory.
#include <CLI/CLI.hpp>
#include <string>

#include "engine/run_config.h"

namespace flowarrest::cli {

struct RunCommandOptions {
  std::string config_path;  // empty: the embedded default (configs/demo.json)
  std::string out_dir;
  std::string resume_dir;  // continue the interrupted run of this output directory
  bool force = false;
  bool quiet = false;
  bool print_config = false;
  bool check = false;  // validate, build the start and take the first steps; write nothing
};

// How many steps `--check` takes: enough for a bad start or an unstable step to show.
constexpr long kCheckSteps = 100;

// The run config at `path`, or the embedded default (configs/demo.json) when it is empty;
// and the name error messages give it. Throws ConfigError.
RunConfig load_config_or_demo(const std::string& path);
std::string config_or_demo_name(const std::string& path);

void add_run_command(CLI::App& app, RunCommandOptions& options);
// Returns the process exit status: 0 done, 1 the run failed, 2 bad input, 3 interrupted by
// SIGTERM or SIGINT with a checkpoint written (continue with --resume).
int run_command(const RunCommandOptions& options);

}  // namespace flowarrest::cli
