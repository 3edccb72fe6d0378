#pragma once
// One run from a RunConfig to its output directory:
//   DIR/config.json      the resolved config (every default filled in, engine version)
//   DIR/timeseries.csv   one row per sample
//   DIR/summary.json     final observables, counts and speed
//   DIR/dump.lammpstrj   LAMMPS text dump snapshots, when dump_every > 0
// The files are written into DIR.partial and renamed to DIR only when the run completes, so a
// failed or interrupted run never leaves a directory that looks like a result.
#include <filesystem>
#include <functional>
#include <stdexcept>

#include "engine/observables.h"
#include "engine/run_config.h"
#include "engine/simulation.h"

namespace flowarrest {

// The input is fine but the dynamics failed (non-finite values, a collapsed cell).
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The output directory cannot be used (it exists, or cannot be written).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  bool overwrite = false;  // replace an existing DIR once the new run has completed
  std::function<void(const Sample&, long total_steps)> on_sample;
};

struct RunResult {
  Sample final;
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
};

// Builds the initial simulation a config describes. Throws ConfigError, DataFileError,
// PlacementError or CellTooSmallError for bad input.
Simulation make_simulation(const RunConfig& config);

RunResult run_to_directory(const RunConfig& config, const std::filesystem::path& out_dir,
                           const RunOptions& options = {});

}  // namespace flowarrest
