#pragma once
// One run from a RunConfig to its output directory:
//   DIR/config.json      the resolved config (every default filled in, engine version)
//   DIR/timeseries.csv   one row per sample
//   DIR/summary.json     status, final observables, counts and speed; under stress control
//                        also the outcome, t_arrest and steady-state means with errors
//   DIR/dump.lammpstrj   LAMMPS text dump snapshots, when dump_every > 0
//   DIR/final_state.bin  the dynamical state at the end, unless the dynamics failed: what a
//                        child run continues (engine/final_state.h)
// The files are written into DIR.partial and renamed to DIR when the run ends. A run whose
// dynamics failed (non-finite values, a diverged, collapsed or too thin cell) is still a
// result, with status "failed" and the reason; a run stopped by bad input or an exception
// never leaves a directory that looks like a result.
//
// Checkpoints (DIR.partial/checkpoint.bin) are written every checkpoint_every steps and every
// checkpoint_every_seconds of wall time (each rounded up to the next sample step), and after
// the step during which a stop is requested (any step). A periodic checkpoint that cannot be
// written is logged and the run goes on with the previous one; a requested one that cannot be
// written is an error. A run resumed from a checkpoint writes the same bytes as an
// uninterrupted run, apart from wall-clock figures in summary.json.
#include <atomic>
#include <filesystem>
#include <exception>
#include <functional>
#include <optional>
#include <stdexcept>

#include "engine/lammps_data.h"
#include "engine/observables.h"
#include "engine/outcome.h"
#include "engine/run_config.h"
#include "engine/simulation.h"
#include "engine/steady_state.h"

namespace flowarrest {

// The output directory cannot be used (it exists, or cannot be written).
class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& what, int error_number = 0)
      : std::runtime_error(what), error_number_(error_number) {}
  // The errno of the write that failed (ENOSPC: the disk is full), 0 when none applies.
  int error_number() const { return error_number_; }

 private:
  int error_number_;
};

// Whether an error means the disk is full (ENOSPC, or a quota: EDQUOT): a run stopped by it
// keeps its last checkpoint and can go on once there is room.
bool is_out_of_space(const std::exception& e);

struct RunOptions {
  bool overwrite = false;  // replace an existing DIR once the new run has completed
  // Continue from DIR.partial/checkpoint.bin instead of starting afresh. The config must be
  // the one the checkpoint was written with (DIR.partial/config.json). DIR itself must not
  // exist unless overwrite is set.
  bool resume = false;
  // Polled after every step; when set, the run writes a checkpoint and returns with
  // interrupted = true, leaving DIR.partial for a later resume (signal handlers set it).
  // The last step of the run is completed instead.
  const std::atomic<bool>* stop_requested = nullptr;
  std::function<void(const Sample&, long total_steps)> on_sample;
  // Called once the run is set up (output directory, initial state or checkpoint restored),
  // before the first step, with the step it starts from (0, or the checkpoint's): what fails
  // after it is a failure of the run, not of its input.
  std::function<void(long first_step)> on_start;
  // Called after every step, before stop_requested is polled; for tests (to stop at a given
  // step), not for production use.
  std::function<void(long step)> on_step;
};

// Where a run keeps its work until it ends: DIR.partial, and its checkpoint inside.
std::filesystem::path partial_directory(const std::filesystem::path& out_dir);
std::filesystem::path checkpoint_path(const std::filesystem::path& out_dir);

struct RunResult {
  Sample final;
  long steps = 0;               // steps run (fewer than configured after an early arrest)
  bool interrupted = false;     // stopped on request; DIR.partial holds a checkpoint
  std::string failure;          // empty when the dynamics completed
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
  // Stress control only.
  bool has_outcome = false;
  Outcome outcome = Outcome::kUndecided;
  double arrest_time = -1;      // simulation units; -1 unless arrested
  SteadyState steady;           // means over the arrested plateau or the flowing window
};

// The particles and cell a config starts from, before any step: the seeded random start or
// the data file's contents. Throws DataFileError (also for fewer than 2 atoms) or
// PlacementError for bad input.
SystemState initial_state(const RunConfig& config);

// Builds the simulation a config describes from its initial state (initial_state(config)).
// Throws, besides initial_state's errors, DataFileError for a data file whose initial forces
// are not finite (coincident or deeply overlapping atoms) or whose cell is too small for the
// interaction range, and CellTooSmallError for a random start's cell.
Simulation make_simulation(const RunConfig& config, SystemState state);
Simulation make_simulation(const RunConfig& config);
// The one line (without "error: ") for an error in making a run's start: a bad data file,
// an unplaceable start.phi, a cell too small for the interaction range, naming the config
// and its field; nothing for any other error. Every command refuses the same starts alike.
std::optional<std::string> start_error_message(const std::exception& e, const std::string& config_name);
// The config field such an error is about ("start.path", "start.phi"; "" for the cell), or
// nothing for any other error.
std::optional<std::string> start_error_field(const std::exception& e);

RunResult run_to_directory(const RunConfig& config, const std::filesystem::path& out_dir,
                           const RunOptions& options = {});

// The start and the first `max_steps` steps (at most the config's) of a run, in memory,
// writing nothing: how `--check` tells that a config runs without running it. Throws as
// make_simulation does for a bad start; returns why the dynamics failed, or nothing.
std::optional<std::string> check_first_steps(const RunConfig& config, long max_steps);

}  // namespace flowarrest
