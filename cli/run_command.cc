#include "cli/run_command.h"
#include "cli/help_text.h"

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "cli/demo_config.h"
#include "cli/judgement_text.h"
#include "cli/progress.h"
#include "engine/checkpoint.h"
#include "engine/lammps_data.h"
#include "engine/run.h"
#include "engine/run_config.h"

namespace flowarrest::cli {

std::string config_or_demo_name(const std::string& path) {
  return path.empty() ? "configs/demo.json (embedded)" : path;
}

RunConfig load_config_or_demo(const std::string& path) {
  if (path.empty()) return parse_run_config(kDemoConfig, config_or_demo_name(path));
  return load_run_config(path);
}

void add_run_command(CLI::App& app, RunCommandOptions& o) {
  CLI::App* run = add_described_subcommand(
      app, "run", "Run one simulation from a JSON config (default: the embedded demo)",
      "Run one simulation from a JSON config and write config.json, summary.json, "
      "timeseries.csv, final_state.bin (what a run with start {\"kind\": \"run\"} continues) "
      "and (with dump_every > 0) dump.lammpstrj into the output directory. "
      "Without CONFIG it runs the embedded default, configs/demo.json.");
  run->add_option("CONFIG", o.config_path,
                  "Run config (JSON; fields documented in README.md). Default: the embedded "
                  "configs/demo.json");
  run->add_option("--out,-o", o.out_dir,
                  "Output directory; it must not exist yet (see --force). Written as "
                  "DIR.partial and renamed when the run completes");
  run->add_option("--resume", o.resume_dir,
                  "Continue the interrupted run whose output directory is DIR, from "
                  "DIR.partial/checkpoint.bin and with its DIR.partial/config.json; the result is "
                  "bit-identical to an uninterrupted run")
      ->excludes("CONFIG")
      ->excludes("--out");
  run->add_flag("--force", o.force,
                "Replace an existing output directory once the run completes (and discard an "
                "interrupted run's checkpoint)");
  run->add_flag("--quiet,-q", o.quiet, "No progress output");
  run->add_flag("--print-config", o.print_config,
                "Print the resolved config (every default filled in) and exit without running");
  run->add_flag("--check", o.check,
                "Check the config without running it: validate every field, build the start and "
                "take the first " + std::to_string(kCheckSteps) + " steps in memory; writes nothing")
      ->excludes("--resume")
      ->excludes("--print-config");
}

namespace {

// The config as error messages name it.
std::string resumed_config_path(const RunCommandOptions& o) {
  return (partial_directory(o.resume_dir) / "config.json").string();
}

std::string config_name(const RunCommandOptions& o) {
  if (!o.resume_dir.empty()) return resumed_config_path(o);
  return config_or_demo_name(o.config_path);
}

// Whether a path exists; an OutputError naming it when that cannot be told.
bool path_exists(const std::filesystem::path& path) {
  std::error_code ec;
  const bool found = std::filesystem::exists(path, ec);
  if (ec) throw OutputError(fmt::format("{}: cannot access: {}", path.string(), ec.message()));
  return found;
}

RunConfig load(const RunCommandOptions& o) {
  if (!o.resume_dir.empty()) {
    if (!path_exists(checkpoint_path(o.resume_dir))) {
      throw OutputError(fmt::format("{}: no checkpoint to resume from ({} has {})", o.resume_dir,
                                    partial_directory(o.resume_dir).string(),
                                    path_exists(o.resume_dir)
                                        ? "no checkpoint; the run has completed"
                                        : "no checkpoint"));
    }
    return load_run_config(resumed_config_path(o));
  }
  return load_config_or_demo(o.config_path);
}

// SIGTERM (Slurm's warning before a time limit) or SIGINT ask the run to checkpoint and stop;
// a second signal gets the default action.
std::atomic<bool> g_stop_requested{false};

extern "C" void request_stop(int signal) {
  g_stop_requested.store(true);
  std::signal(signal, SIG_DFL);
}

// A staged run's stages, one line each, from its summary.json; the outcome lines that follow
// are the last stage's, on its own clock.
void print_stages(const std::string& out_dir) {
  std::ifstream in(std::filesystem::path(out_dir) / "summary.json");
  const auto summary = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!summary.is_object() || !summary.contains("stages")) return;
  std::cout << "stages (times of the run; each stage judged on its own clock):\n";
  for (const auto& stage : summary["stages"]) {
    const auto& end = stage["applied_at_end"];
    const std::string arrest = stage["t_arrest_tc"].is_number()
                                   ? fmt::format(" at {:.6g} t_c into it", stage["t_arrest_tc"].get<double>())
                                   : "";
    std::cout << fmt::format("  {}: t = {:.6g} .. {:.6g} t_c, p_a = {:.6g}, tau_a/p_a = {:.6g}{}: {}{} (ended by {})\n",
                             stage["stage"].get<int>(), stage["from_tc"].get<double>(), stage["to_tc"].get<double>(),
                             end["pressure"].get<double>(), end["stress_ratio"].get<double>(),
                             stage["ramp"].get<bool>() ? " (ramped)" : "", stage["outcome"].get<std::string>(), arrest,
                             stage["ended_by"].get<std::string>());
  }
  std::cout << "the last stage's ";
}

void print_summary(const RunResult& r, const std::string& out_dir, double tc) {
  const Sample& s = r.final;
  std::cout << fmt::format(
      "{} {} steps (t = {:.6g} t_c) in {:.2f} s, {:.3g} particle-steps/s\n"
      "  final: phi = {:.5f}  Z = {:.3f}  contacts = {} (sliding {})\n"
      "         p = {:.6e}  tau = {:.6e}  mu = {:.4f}  I = {:.3e}\n"
      "         kinetic energy = {:.6e} (rotational {:.6e})  flips = {}  neighbour builds = {}\n",
      r.failure.empty() ? "completed" : "stopped after", r.steps, s.time / tc, r.wall_seconds,
      r.particle_steps_per_second, s.phi, s.coordination, s.contacts, s.sliding, s.pressure,
      s.shear_stress, s.stress_ratio, s.inertial_number,
      s.kinetic_translational + s.kinetic_rotational, s.kinetic_rotational, s.flips,
      s.neighbor_builds);
  print_stages(out_dir);
  if (r.has_outcome) std::cout << judgement_text({r.outcome, r.arrest_time, r.steady}, tc);
  std::cout << fmt::format("results in {}/\n", out_dir);
}

// An exception's message on one line.
std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

// --check: the first steps in memory. A run whose dynamics fail that early fails as the
// run would (status 1); bad input is refused as the run would refuse it (status 2).
int check_command(const RunConfig& config, const std::string& name) {
  if (const auto failure = check_first_steps(config, kCheckSteps)) {
    std::cerr << "error: " << name << ": the run fails: " << *failure << "\n";
    return 1;
  }
  std::cout << fmt::format("{}: ok: {} steps checked of {}; nothing written\n", name,
                           std::min(kCheckSteps, config.steps), config.steps);
  return 0;
}

}  // namespace

int run_command(const RunCommandOptions& o) {
  // Set once the run is under way: what goes wrong after that is a failed run (exit 1), not
  // bad input (exit 2).
  bool started = false;
  try {
    const RunConfig config = load(o);
    if (o.print_config) {
      std::cout << to_json(config).dump(2) << "\n";
      return 0;
    }
    if (o.check) return check_command(config, config_name(o));
    const std::string out_dir = o.resume_dir.empty() ? o.out_dir : o.resume_dir;
    if (out_dir.empty()) {
      std::cerr << "error: run: --out DIR (or --resume DIR) is required\n";
      return 2;
    }
    ProgressReporter progress(!o.quiet, collision_time(config.contact));
    RunOptions options;
    options.overwrite = o.force;
    options.resume = !o.resume_dir.empty();
    options.stop_requested = &g_stop_requested;
    options.on_sample = [&](const Sample& s, long total) { progress.update(s, total); };
    options.on_start = [&](long first_step) {
      started = true;
      progress.start(first_step);
    };
    std::signal(SIGTERM, request_stop);
    std::signal(SIGINT, request_stop);
    const RunResult result = run_to_directory(config, out_dir, options);
    progress.finish();
    if (result.interrupted) {
      std::cerr << fmt::format(
          "interrupted at step {}: checkpoint written to {}; continue with: flowarrest run "
          "--resume {}\n",
          result.steps, checkpoint_path(out_dir).string(), out_dir);
      return 3;
    }
    print_summary(result, out_dir, collision_time(config.contact));
    if (!result.failure.empty()) {
      std::cerr << "error: run failed: " << result.failure << " (recorded in " << out_dir
                << "/summary.json)\n";
      return 1;
    }
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    // Not the run's fault: the campaign manager stops instead of counting it as a failure.
    if (is_out_of_space(e)) {
      std::cerr << "error: out of disk space: " << one_line(e.what())
                << " (a checkpoint written earlier is kept)\n";
      return 4;
    }
    if (const auto message = start_error_message(e, config_name(o))) {
      std::cerr << "error: " << *message << "\n";
      return 2;
    }
    // Output and checkpoint errors, and anything unexpected (a std::filesystem or allocation
    // error, say): bad input before the run starts, a failed run after.
    if (started) {
      std::cerr << "error: run failed: " << one_line(e.what()) << "\n";
      return 1;
    }
    std::cerr << "error: " << one_line(e.what()) << "\n";
  }
  return 2;
}

}  // namespace flowarrest::cli
