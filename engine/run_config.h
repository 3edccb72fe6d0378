#pragma once
// RunConfig: one simulation as a user writes it in JSON, with every default filled in.
// Parsing is strict: an unknown field, a wrong type or a non-physical value is a ConfigError
// naming the file and the field, so that a typo never silently falls back to a default.
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "engine/contact_law.h"
#include "engine/outcome.h"
#include "engine/protocol.h"
#include "engine/random_start.h"
#include "engine/stress_schedule.h"

namespace flowarrest {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& field, const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, field_, message_;
};

// Start from a LAMMPS data file (atom_style sphere); path is relative to the config file.
struct DataFileStart {
  std::string path;
};
// Start from the final state of the finished run in path (relative to the config file):
// particles, spins, cell, cell momentum and contact history, continued bit for bit. The run's
// own clock, outcome detector and time series start afresh (docs/protocol-paths.md).
struct RunStart {
  std::string path;    // absolute once parsed
  std::string parent;  // the final state's checksum (16 hex digits): the parent's identity
};
using StartSpec = std::variant<RandomStartSpec, DataFileStart, RunStart>;

struct RunConfig {
  StartSpec start = RandomStartSpec{};
  ContactParams contact;
  double dt_tc = 0.02;  // time step in units of the binary collision time t_c
  double skin = 0.2;
  Protocol protocol = FixedCell{};
  // Stress control only: the run as stages (protocol.stages); empty, it is one stage at the
  // protocol's stress. With stages, steps is their sum, the longest the run can last.
  std::vector<StressStage> stages;
  long steps = 10000;  // or given as duration_tc (the run's length in collision times)
  long sample_every = 100;
  long dump_every = 0;  // 0: no dumps
  long checkpoint_every = 0;              // steps between checkpoints; 0: none by steps
  double checkpoint_every_seconds = 300;  // wall seconds between checkpoints; 0: none by time
  // Stress control: how the outcome is decided and where steady means are taken.
  OutcomeCriteria outcome;
  double flow_window_from = 0.5;  // a flowing run averages over the last (1 - this) of the run
  int blocks = 10;                // blocks for the standard errors

  // The time step in simulation units: dt_tc * t_c.
  double dt() const { return dt_tc * collision_time(contact); }
};

// Parses and validates a config. `file` names the source in error messages and anchors
// relative data-file paths.
RunConfig parse_run_config(const std::string& text, const std::string& file);
RunConfig load_run_config(const std::string& path);
// The resolved config, every default present, as written to DIR/config.json.
nlohmann::json to_json(const RunConfig& config);

}  // namespace flowarrest
