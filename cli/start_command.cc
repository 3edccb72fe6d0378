#include "cli/start_command.h"
#include "cli/help_text.h"

#include <fmt/format.h>
#include <iostream>
#include <sstream>

#include "campaign/text_file.h"
#include "cli/run_command.h"
#include "engine/lammps_data.h"
#include "engine/neighbor_list.h"
#include "engine/random_start.h"
#include "engine/run.h"
#include "engine/run_config.h"

namespace flowarrest::cli {

void add_start_command(CLI::App& app, StartCommandOptions& o) {
  CLI::App* start = add_described_subcommand(
      app, "start", "Write a run's initial configuration as a LAMMPS data file",
      "Write the initial configuration a run config starts from (its seeded random start, or "
      "its data file) as a LAMMPS data file (atom_style sphere, triclinic, with velocities). "
      "`flowarrest run` with start {\"kind\": \"data_file\", \"path\": FILE} then gives the same "
      "run to the last bit, and LAMMPS can read_data the same state. Without CONFIG it writes "
      "the start of the embedded default, configs/demo.json.");
  start->add_option("CONFIG", o.config_path,
                    "Run config (JSON, as for `flowarrest run`). Default: the embedded "
                    "configs/demo.json");
  start->add_option("--out,-o", o.out_path,
                    "The data file to write (replaced atomically if it exists)")
      ->required();
}

namespace {

std::string data_file_text(const SystemState& state) {
  std::ostringstream text;
  write_lammps_data(text, state.particles, state.box);
  return text.str();
}

std::string start_description(const RunConfig& config) {
  if (const auto* random = std::get_if<RandomStartSpec>(&config.start)) {
    return fmt::format("random start, seed {}, phi {}", random->seed, random->phi);
  }
  if (const auto* run = std::get_if<RunStart>(&config.start)) {
    return fmt::format("the final state of the run in {} (parent {})", run->path, run->parent);
  }
  return fmt::format("from {}", std::get<DataFileStart>(config.start).path);
}

int write_start(const StartCommandOptions& o) {
  const RunConfig config = load_config_or_demo(o.config_path);
  const SystemState state = initial_state(config);
  // Refuse what `run` would refuse (overlapping atoms, a cell too small for the interaction
  // range): a start that cannot run is no start.
  make_simulation(config, state);
  try {
    write_atomically(o.out_path, data_file_text(state));
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: --out: " << e.what() << "\n";
    return 2;
  }
  const TriclinicBox& box = state.box;
  std::cout << fmt::format("{}: {} atoms ({}), cell {:.6g} x {:.6g} x {:.6g}, phi = {:.6g}\n",
                           o.out_path, state.particles.size(), start_description(config), box.lx(),
                           box.ly(), box.lz(), state.particles.solid_volume() / box.volume());
  return 0;
}

}  // namespace

int start_command(const StartCommandOptions& o) {
  const std::string config = config_or_demo_name(o.config_path);
  try {
    return write_start(o);
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << start_error_message(e, config).value_or(config + ": " + e.what()) << "\n";
  }
  return 2;
}

}  // namespace flowarrest::cli
