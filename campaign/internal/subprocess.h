#pragma once
// Running an external program (sbatch, squeue, scontrol, scancel) without a shell: arguments
// go to execvp as they are, so no value is ever interpreted by a shell.
#include <string>
#include <vector>

namespace flowarrest::campaign::internal {

struct ProgramResult {
  int exit_status = -1;  // the exit status, or 128 + the signal; 127 when it could not start
  std::string out, err;
  bool ok() const { return exit_status == 0; }
};

// Runs argv[0] (looked up on PATH) with stdin from /dev/null and collects both outputs.
ProgramResult run_program(const std::vector<std::string>& argv);

}  // namespace flowarrest::campaign::internal
