#pragma once
// `flowarrest analyze-lammps`: the outcome and steady-state means of a stress-controlled
// LAMMPS run, from the thermo table of its log, judged by the same rules as a flowarrest run
// (RunJudge) under a flowarrest run config that describes the LAMMPS run (its pressure,
// time step, outcome criteria and averaging).
#include <CLI/CLI.hpp>
#include <string>

namespace flowarrest::cli {

struct AnalyzeLammpsOptions {
  std::string log_path;
  std::string config_path;
  std::string out_path;  // empty: print only
};

void add_analyze_lammps_command(CLI::App& app, AnalyzeLammpsOptions& options);
// Returns the process exit status: 0 judged, 2 bad input (log, config, unwritable output),
// with one line naming the file and the line, column or field.
int analyze_lammps_command(const AnalyzeLammpsOptions& options);

}  // namespace flowarrest::cli
