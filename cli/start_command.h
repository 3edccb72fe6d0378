#pragma once
// `flowarrest start`: the initial configuration a run config starts from (the seeded random
// gas, or its data file) written as a LAMMPS data file, so that another code (LAMMPS) can
// start from the very same state, and `flowarrest run` from the file gives the random start's
// run to the last bit.
#include <CLI/CLI.hpp>
#include <string>

namespace flowarrest::cli {

struct StartCommandOptions {
  std::string config_path;  // empty: the embedded default (configs/demo.json)
  std::string out_path;
};

void add_start_command(CLI::App& app, StartCommandOptions& options);
// Returns the process exit status: 0 written, 2 bad input (config, data file, unwritable
// output), with one line naming the file and the field.
int start_command(const StartCommandOptions& options);

}  // namespace flowarrest::cli
