#include "cli/analyze_lammps_command.h"
#include "cli/help_text.h"

#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

#include "campaign/text_file.h"
#include "cli/judgement_text.h"
#include "engine/lammps_log.h"
#include "engine/run_config.h"
#include "engine/run_judge.h"
#include "engine/thermo_samples.h"

namespace flowarrest::cli {

namespace {

using nlohmann::json;

std::string column_list() {
  std::string names;
  for (const char* name : kThermoSampleColumns) names += (names.empty() ? "" : " ") + std::string(name);
  return names;
}

// Relative agreement asked of the log's time step and the config's: far above the round-off
// of Time printed with 17 digits (and of a dt typed with 7), far below any difference that
// would make it another run (another dt_tc, or contact parameters that change t_c).
constexpr double kTimeStepTolerance = 1e-6;

}  // namespace

void add_analyze_lammps_command(CLI::App& app, AnalyzeLammpsOptions& o) {
  CLI::App* analyze = add_described_subcommand(
      app, "analyze-lammps", "Judge a LAMMPS run's log by the rules of a flowarrest run",
      fmt::format(
          "Judge a stress-controlled LAMMPS run from the thermo table of its log, by the rules "
          "of a flowarrest run: print its outcome and steady-state means in the format of "
          "`flowarrest run`. The log's thermo table (every run's, concatenated) needs the "
          "columns: {} (Step and Time; the cell; `compute vir all pressure NULL virial`, the "
          "contact stress; the volume fraction; Z, the sum of compute contact/atom over N). "
          "The strain rate is the finite difference of the cell between rows, intervals with "
          "a box flip left out; the fabric is not in a log. bench/lammps/in.crosscheck prints "
          "this table.",
          column_list()));
  analyze->add_option("LOG", o.log_path, "LAMMPS log file")->required();
  analyze->add_option("--config", o.config_path,
                      "The flowarrest run config (JSON) that describes the LAMMPS run: "
                      "protocol 'stress' with its pressure, the contact parameters and dt_tc "
                      "(the log's time step must match), the outcome criteria, "
                      "flow_window_from and blocks")
      ->required();
  analyze->add_option("--out,-o", o.out_path,
                      "Also write the verdict as JSON (outcome, t_arrest_tc, steady_state as in "
                      "summary.json; observables not in a log are null), atomically");
}

namespace {

void check_protocol(const RunConfig& config, const std::string& path) {
  if (!std::holds_alternative<StressControlled>(config.protocol)) {
    throw ConfigError(path, "protocol.kind",
                      fmt::format("analyze-lammps judges stress-controlled runs: must be "
                                  "\"stress\" (got \"{}\")",
                                  protocol_name(config.protocol)));
  }
}

// The config's dt must be the LAMMPS run's, or its times (and so the windows in t_c) mean
// something else. Called once thermo_samples has found the columns and two rows at least.
void check_time_step(const ThermoTable& table, const RunConfig& config, const std::string& config_path) {
  const std::size_t step = table.column("Step", "");
  const std::size_t time = table.column("Time", "");
  const auto& a = table.rows[0];
  const auto& b = table.rows[1];
  const double dt = (b[time] - a[time]) / (b[step] - a[step]);
  if (!(std::fabs(dt - config.dt()) <= kTimeStepTolerance * config.dt())) {
    throw LammpsLogError(fmt::format(
        "{}:{}: column 'Time': the log's time step {:.17g} is not the config's dt = dt_tc t_c = "
        "{:.17g} ({}): the config does not describe this run",
        table.source, table.lines[1], dt, config.dt(), config_path));
  }
}

struct Analysis {
  Judgement judgement;
  long rows = 0, samples_judged = 0, flip_intervals = 0;
  double t_end = 0;
};

// The samples fed to the judge as a flowarrest run feeds them: in order, stopping at a
// failed sample, or at a confirmed arrest when the config stops there.
Analysis judge_log(const ThermoTable& table, const ThermoSamples& samples, const RunConfig& config) {
  RunJudge judge(config);
  Analysis a;
  a.rows = static_cast<long>(table.rows.size());
  a.flip_intervals = samples.flip_intervals;
  bool failed = false;
  for (const Sample& s : samples.samples) {
    a.t_end = s.time;
    if (dynamics_failure(s)) {
      failed = true;
      break;
    }
    judge.add(s);
    ++a.samples_judged;
    if (judge.stop_early()) break;
  }
  a.judgement = judge.judge(a.t_end, failed);
  return a;
}

json analysis_json(const Analysis& a, const std::string& log, double tc) {
  json j = judgement_json(a.judgement, tc);
  for (const char* name : kObservablesNotInThermo) j["steady_state"]["means"][name] = nullptr;
  j["log"] = log;
  j["thermo_rows"] = a.rows;
  j["samples_judged"] = a.samples_judged;
  j["flip_intervals_skipped"] = a.flip_intervals;
  j["t_end_tc"] = a.t_end / tc;
  return j;
}

std::vector<std::string> observables_in_thermo() {
  std::vector<std::string> names;
  for (const std::string& name : printed_observables()) {
    bool absent = false;
    for (const char* missing : kObservablesNotInThermo) absent = absent || name == missing;
    if (!absent) names.push_back(name);
  }
  return names;
}

int analyze(const AnalyzeLammpsOptions& o) {
  const RunConfig config = load_run_config(o.config_path);
  check_protocol(config, o.config_path);
  const ThermoTable table = read_lammps_thermo(o.log_path);
  const ThermoSamples samples = thermo_samples(table);
  check_time_step(table, config, o.config_path);
  const Analysis a = judge_log(table, samples, config);
  const double tc = collision_time(config.contact);
  if (!o.out_path.empty()) {
    try {
      write_atomically(o.out_path, analysis_json(a, o.log_path, tc).dump(2) + "\n");
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: --out: " << e.what() << "\n";
      return 2;
    }
  }
  std::cout << fmt::format("{}: {} thermo rows ({} left out: a box flip since the previous row); "
                           "{} judged, to t = {:.6g} t_c\n",
                           o.log_path, a.rows, a.flip_intervals, a.samples_judged, a.t_end / tc);
  std::cout << judgement_text(a.judgement, tc, observables_in_thermo());
  return 0;
}

}  // namespace

int analyze_lammps_command(const AnalyzeLammpsOptions& o) {
  try {
    return analyze(o);
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
  } catch (const LammpsLogError& e) {
    std::cerr << "error: " << e.what() << "\n";
  }
  return 2;
}

}  // namespace flowarrest::cli
