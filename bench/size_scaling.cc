// flowarrest_size_scaling: the engine's cost per particle-step across system sizes, measured
// in one process. Each config's simulation is built once; then every round runs one block of
// steps of each in turn and times it. A shared machine's speed drifts by 15 to 20% over the
// minutes a benchmark script takes, so sizes timed one after the other differ by that much for
// no reason of their own; interleaved blocks share the drift, and the sizes' ratio survives it.
//
// A config may name copies of its start along the cell's lattice vectors, CONFIG@AxBxC: the
// same local structure at A B C times the size, so that what the size alone costs can be told
// from what a different packing costs, and the same copies stacked along different axes show
// whether the particles' order (cell after cell, the last axis slowest) matters.
//
// The step loop alone is timed (no samples, no output), as in `flowarrest run` between
// samples. The first block of each is a warm-up and is not counted.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "engine/replicate.h"
#include "engine/run.h"
#include "engine/run_config.h"
#include "engine/simulation.h"

namespace flowarrest {
namespace {

struct System {
  std::string config;
  std::unique_ptr<Simulation> sim;
  long block_steps = 0;
  double seconds = 0;
  long timed_steps = 0;
  long first_builds = 0, first_selections = 0;
};

inline constexpr long kMaxCopies = 1'000'000;

struct ConfigArgument {
  std::string path;
  Copies copies{1, 1, 1};
};

// CONFIG@AxBxC: the config's path and its copies; the whole argument is the path when it does
// not end in that form. Throws invalid_argument for a count below 1 or more than kMaxCopies
// copies in all.
ConfigArgument parse_config_argument(const std::string& argument) {
  static const std::regex copies_suffix(R"((.*)@(\d+)x(\d+)x(\d+))");
  std::smatch m;
  if (!std::regex_match(argument, m, copies_suffix)) return {argument};
  ConfigArgument c{m[1].str()};
  long product = 1;
  for (int k = 0; k < 3; ++k) {
    const std::string digits = m[k + 2].str();
    const int n = digits.size() > 6 ? 0 : std::stoi(digits);
    c.copies[static_cast<std::size_t>(k)] = n;
    product *= n;
  }
  if (product < 1 || product > kMaxCopies) {
    throw std::invalid_argument(argument + ": copies: each must be at least 1 and their product at most 10^6");
  }
  return c;
}

// Throws ConfigError for a bad config, and invalid_argument naming the config (and its field,
// where there is one) for a start that cannot be made.
System load_system(const std::string& argument, long particle_steps) {
  const ConfigArgument arg = parse_config_argument(argument);
  const RunConfig config = load_run_config(arg.path);
  System s;
  s.config = argument;
  try {
    SystemState start = initial_state(config);
    if (arg.copies != Copies{1, 1, 1}) start = replicate(start, arg.copies);
    s.sim = std::make_unique<Simulation>(make_simulation(config, std::move(start)));
  } catch (const std::exception& e) {
    throw std::invalid_argument(start_error_message(e, arg.path).value_or(arg.path + ": " + e.what()));
  }
  const long n = static_cast<long>(s.sim->particles().size());
  s.block_steps = std::max(1L, particle_steps / n);
  return s;
}

void run_block(System& s, bool timed) {
  const auto start = std::chrono::steady_clock::now();
  s.sim->run(s.block_steps);
  if (!timed) {
    s.first_builds = s.sim->neighbor_list().builds();
    s.first_selections = s.sim->neighbor_list().candidate_selections();
    return;
  }
  s.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.timed_steps += s.block_steps;
}

double particle_steps_per_second(const System& s) {
  return static_cast<double>(s.sim->particles().size()) * static_cast<double>(s.timed_steps) / s.seconds;
}

void print_table(const std::vector<System>& systems) {
  const double reference = particle_steps_per_second(systems.front());
  std::printf("| config | N | steps timed | M particle-steps/s | throughput vs the first | cost per particle-step "
              "vs the first | steps per build | steps per candidate selection |\n|---|---|---|---|---|---|---|---|\n");
  for (const System& s : systems) {
    const double rate = particle_steps_per_second(s);
    const auto& list = s.sim->neighbor_list();
    const double builds = static_cast<double>(list.builds() - s.first_builds);
    const double selections = static_cast<double>(list.candidate_selections() - s.first_selections);
    const auto per = [&](double events) {
      return events > 0 ? fmt::format("{:.0f}", static_cast<double>(s.timed_steps) / events) : std::string("none");
    };
    std::printf("| %s | %zu | %ld | %.2f | %+.1f%% | %+.1f%% | %s | %s |\n", s.config.c_str(),
                s.sim->particles().size(), s.timed_steps, rate / 1e6, 100.0 * (rate / reference - 1.0),
                100.0 * (reference / rate - 1.0), per(builds).c_str(), per(selections).c_str());
  }
}

// Whether every block ran; a failure of the dynamics (a diverged or too thin cell) is told
// with its config.
bool run_round(std::vector<System>& systems, bool timed) {
  for (System& s : systems) {
    try {
      run_block(s, timed);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s: the run failed at step %ld: %s\n", s.config.c_str(), s.sim->step_count(),
                   e.what());
      return false;
    }
  }
  return true;
}

int measure(const std::vector<std::string>& configs, long particle_steps, int rounds, bool quiet) {
  std::vector<System> systems;
  for (const std::string& path : configs) systems.push_back(load_system(path, particle_steps));
  if (!run_round(systems, false)) return 1;
  for (int r = 1; r <= rounds; ++r) {
    if (!run_round(systems, true)) return 1;
    if (!quiet) std::fprintf(stderr, "round %d/%d done\n", r, rounds);
  }
  print_table(systems);
  return 0;
}

}  // namespace
}  // namespace flowarrest

int main(int argc, char** argv) {
  CLI::App app(
      "The engine's cost per particle-step across system sizes, measured in one process: each "
      "round runs one block of steps of every config in turn, so that the machine's drifts in "
      "speed fall on every size alike. Prints a Markdown table; the first config is the "
      "reference.");
  std::vector<std::string> configs;
  long particle_steps = 10'000'000;
  int rounds = 8;
  bool quiet = false;
  app.add_option("CONFIG", configs, "Run configs (flowarrest run's JSON), one system each; CONFIG@AxBxC runs its start repeated A, B and C "
                 "times along the cell's lattice vectors")->required();
  app.add_option("--particle-steps", particle_steps, "Particle-steps per block (steps = this / N, at least 1)")
      ->check(CLI::Range(1L, std::numeric_limits<long>::max()))
      ->capture_default_str();
  app.add_option("--rounds", rounds, "Timed rounds after the warm-up round")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  app.add_flag("--quiet,-q", quiet, "No progress output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  try {
    return flowarrest::measure(configs, particle_steps, rounds, quiet);
  } catch (const flowarrest::ConfigError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  }
  return 2;
}
