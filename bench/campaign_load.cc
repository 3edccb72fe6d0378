// flowarrest_campaign_load: the campaign manager's own costs at 10^3 to 10^5 planned runs,
// with no simulation at all. A synthetic executor completes every run the moment it starts,
// writing the result files a worker would write, with outcomes that follow a made-up
// boundary; everything else is the real code: plan_campaign as `campaign launch` calls it, the
// manager's loop (recording results, refining brackets, starting runs) and the `campaign
// status` and `query` commands, run as the program itself.
//
// What the executor does (writing result files) is timed apart and left out of the manager's
// time per completion: on a cluster the workers do it, on their own nodes.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/campaign_manager.h"
#include "campaign/executor.h"
#include "campaign/internal/subprocess.h"
#include "db/store.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A sweep of `runs` runs: 100 a boundary (ten stress ratios 0.06 apart, ten seeds), over as
// many (mu_s, p_a, N) boundaries as it takes. Refinement (the defaults: two seeds a point,
// tolerance 0.02) then adds two points a boundary, a few more where a point is mixed.
json campaign_of(long runs) {
  struct Shape {
    long runs;
    int mu_s, pressures, sizes;
  };
  static const Shape shapes[] = {{100, 1, 1, 1}, {1000, 5, 2, 1}, {10000, 10, 5, 2}, {100000, 20, 10, 5}};
  for (const Shape& s : shapes) {
    if (s.runs != runs) continue;
    json mu_s = json::array(), pressure = json::array(), sizes = json::array(), ratios = json::array();
    for (int i = 0; i < s.mu_s; ++i) mu_s.push_back(std::round(1000.0 * i / s.mu_s) / 1000);
    for (int i = 0; i < s.pressures; ++i) pressure.push_back(1e-5 * (i + 1));
    for (int i = 0; i < s.sizes; ++i) sizes.push_back(500 * (i + 1));
    for (int i = 0; i < 10; ++i) ratios.push_back(0.06 * i);
    return {{"name", fmt::format("load-{}", runs)},
            {"base", {{"start", {{"kind", "random"}, {"phi", 0.1}}}}},
            {"sweep", {{"mu_s", mu_s}, {"stress_ratio", ratios}, {"pressure", pressure}, {"N", sizes}, {"seeds", 10}}},
            {"duration_tc", 3000}};
  }
  throw std::invalid_argument(fmt::format("--runs: {} is not one of 100, 1000, 10000, 100000", runs));
}

// The made-up boundary: a run arrests below mu_c(mu_s, p_a), a little above or below it from
// seed to seed, so that the points nearest the boundary are sometimes mixed.
struct SyntheticRun {
  double mu_s, stress_ratio, pressure;
  long n, seed;

  explicit SyntheticRun(const json& spec)
      : mu_s(spec["contact"]["mu_s"]), stress_ratio(spec["protocol"]["stress_ratio"]),
        pressure(spec["protocol"]["pressure"]), n(spec["N"]), seed(spec["seed"]) {}

  double mu_c() const { return 0.1 + 0.3 * mu_s / (mu_s + 0.1) - 0.01 * std::log10(pressure / 1e-5); }
  bool arrests() const { return stress_ratio < mu_c() + 0.003 * static_cast<double>(seed % 3 - 1); }

  // As large as the engine's (about 2.7 kB written compactly, as the database holds it): full
  // precision numbers, and a block of final values like its "final".
  json summary() const {
    const double gap = std::abs(mu_c() - stress_ratio);
    const auto noise = [&](double k) { return 1e-3 * std::sin(k + 7.0 * static_cast<double>(seed) + 100.0 * mu_s); };
    json means = json::object();
    for (std::size_t k = 0; k < db::kMeasuredNames.size(); ++k) {
      const double x = static_cast<double>(k);
      const double value = arrests() ? 0.6 - 0.01 * x : 0.5 + gap * x;
      means[db::kMeasuredNames[k]] = {{"mean", value + noise(x)}, {"error", 1e-3 + std::abs(noise(x + 0.5))}};
    }
    json final_values = json::object();
    for (int k = 0; k < 40; ++k) final_values[fmt::format("value_{:02d}", k)] = 1.0 / 3.0 + noise(k);
    return {{"N", n},
            {"collision_time", 2.2569867895723683},
            {"dt", 0.045139735791447366},
            {"engine_version", "synthetic"},
            {"final", final_values},
            {"outcome", arrests() ? "arrest" : "flow"},
            {"protocol", "stress"},
            {"status", "completed"},
            {"t_arrest_tc", arrests() ? json(100.0 / (gap + 0.01)) : json(nullptr)},
            {"steady_state", {{"blocks", 6}, {"means", means}}},
            {"total_strain", arrests() ? 0.1 + noise(1) : 10.0 + noise(2)},
            {"steps", 1000000},
            {"wall_seconds", 100.0 + static_cast<double>(n) / 10 + noise(3)}};
  }

  // 200 rows: as many as the manager keeps of a long run's series.
  std::string timeseries_csv() const {
    std::string csv = "time,phi,mu,p,gdot,I,Z\n";
    for (int row = 0; row < 200; ++row) {
      csv += fmt::format("{},{},{},{},{},{},{}\n", 10.0 * row, 0.55 + 0.001 * row, stress_ratio, pressure,
                         arrests() ? 1e-7 : 1e-3, arrests() ? 1e-6 : 1e-2, 4.0 + 0.01 * row);
    }
    return csv;
  }
};

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

// Every run it starts has finished by the next wait(), with the files a worker leaves in out/.
// It stops the manager after a given number of completions, for a campaign too slow to end.
class InstantExecutor final : public Executor {
 public:
  InstantExecutor(fs::path work_dir, std::size_t slots, long stop_after, std::atomic<bool>& stop)
      : Executor(std::move(work_dir)), slots_(slots), stop_after_(stop_after), stop_(stop) {}

  std::size_t free_slots() const override { return slots_ - finished_.size(); }
  int running() const override { return static_cast<int>(finished_.size()); }
  bool adopts(std::int64_t, const std::string&, std::int64_t) const override { return false; }

  std::vector<StartedRun> start(const std::vector<RunTask>& queued) override {
    const auto start = Clock::now();
    std::vector<StartedRun> started;
    for (const RunTask& task : queued) {
      if (finished_.size() >= slots_) break;
      write_result(task);
      finished_.push_back({task.run_id, task.hash, RunCompletion::Kind::kFinished, ""});
      started.push_back({task.run_id, "bench", 0});
    }
    seconds_ += seconds_since(start);
    return started;
  }

  std::vector<RunCompletion> wait(double) override {
    completions_ += static_cast<long>(finished_.size());
    if (stop_after_ > 0 && completions_ >= stop_after_) stop_.store(true);
    return std::exchange(finished_, {});
  }
  std::vector<RunCompletion> stop() override { return wait(0); }

  double seconds() const { return seconds_; }  // spent writing result files
  long completions() const { return completions_; }

 private:
  void write_result(const RunTask& task) const {
    const SyntheticRun run(json::parse(task.spec_json));
    const fs::path out = run_dir(task.hash) / "out";
    fs::create_directories(out);
    write_text(out / "timeseries.csv", run.timeseries_csv());
    write_text(out / "summary.json", run.summary().dump());
  }

  std::size_t slots_;
  long stop_after_;
  std::atomic<bool>& stop_;
  std::vector<RunCompletion> finished_;
  double seconds_ = 0;
  long completions_ = 0;
};

// Seconds one `flowarrest ...` takes, start to exit, its output read and dropped.
double time_command(const std::string& program, std::vector<std::string> args) {
  args.insert(args.begin(), program);
  const auto start = Clock::now();
  const campaign::internal::ProgramResult r = campaign::internal::run_program(args);
  const double seconds = seconds_since(start);
  if (!r.ok()) throw std::runtime_error(fmt::format("{} {} failed ({}): {}", program, args[1], r.exit_status, r.err));
  return seconds;
}

struct Measurement {
  long planned = 0, completions = 0;
  bool complete = false;
  double planning = 0, status = 0, state_points = 0, filtered = 0, campaign = 0, manager = 0;
};

struct Settings {
  std::size_t slots = 8;
  long stop_after = 0;
  fs::path dir;
  std::string program;
  bool quiet = false;
};

// The commands a user runs while the campaign goes on.
void time_commands(const Settings& s, const std::string& db, Measurement& m) {
  m.status = time_command(s.program, {"campaign", "status", "--db", db});
  m.state_points = time_command(s.program, {"query", "--db", db, "--state-points"});
  m.filtered = time_command(s.program, {"query", "--db", db, "--mu-s", "0.5", "--outcome", "arrest"});
}

Measurement measure(long runs, const Settings& s) {
  const fs::path dir = s.dir / fmt::format("load-{}", runs);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db_path = (dir / "campaign.sqlite").string();
  const CampaignConfig config = parse_campaign_config(campaign_of(runs).dump(), "campaign_load");
  Measurement m;
  db::Store store = db::Store::open(db_path);
  auto start = Clock::now();
  const std::int64_t id = plan_campaign(store, config);
  m.planning = seconds_since(start);
  m.planned = static_cast<long>(store.runs(id).size());
  if (!s.quiet) std::fprintf(stderr, "%ld runs planned in %.2f s; running the campaign\n", m.planned, m.planning);

  std::atomic<bool> stop{false};
  InstantExecutor executor(campaign_work_dir(db_path), s.slots, s.stop_after, stop);
  CampaignOptions options;
  options.show_progress = false;
  options.stop_requested = &stop;
  start = Clock::now();
  const CampaignOutcome outcome = run_campaign_with(executor, store, id, config, options, 0);
  m.campaign = seconds_since(start);
  m.manager = m.campaign - executor.seconds();
  m.completions = executor.completions();
  m.complete = !outcome.interrupted;
  if (!s.quiet) std::fprintf(stderr, "%ld completions in %.2f s; timing the commands\n", m.completions, m.campaign);
  time_commands(s, db_path, m);
  return m;
}

void print_table(const std::vector<Measurement>& rows, const Settings& s) {
  std::printf("| planned runs | planning (s) | `campaign status` (s) | `query --state-points` (s) | "
              "`query --mu-s --outcome` (s) | per completion (ms) | runs done | whole campaign (s) |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Measurement& m : rows) {
    const std::string whole = m.complete ? fmt::format("{:.1f}", m.campaign) : "stopped";
    std::printf("| %ld | %.2f | %.3f | %.3f | %.3f | %.2f | %ld | %s |\n", m.planned, m.planning, m.status,
                m.state_points, m.filtered, 1e3 * m.manager / static_cast<double>(std::max(1L, m.completions)),
                m.completions, whole.c_str());
  }
  std::printf("\n%zu executor slots%s. Per completion: the manager's time over the campaign (recording, refining, "
              "starting), the synthetic executor's file writing left out, divided by the runs done.\n",
              s.slots, s.stop_after > 0 ? fmt::format("; stopped after {} completions", s.stop_after).c_str() : "");
}

}  // namespace
}  // namespace flowarrest

int main(int argc, char** argv) {
  CLI::App app(
      "The campaign manager's costs with no simulation: planning, `campaign status`, `query` and the "
      "bookkeeping per completed run, at each planned size, with an executor that completes runs "
      "instantly with synthetic results. Prints a Markdown table.");
  std::vector<long> runs{1000, 10000, 100000};
  flowarrest::Settings settings;
  std::string dir = "bench/data/campaign-load";
  settings.program = FLOWARREST_BINARY;
  app.add_option("--runs", runs, "Planned runs of each campaign: 100, 1000, 10000 or 100000")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--slots", settings.slots, "Runs the executor holds at once (a pool's workers)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--stop-after", settings.stop_after,
                 "Stop each campaign after this many completions (0: run it to the end)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--dir", dir, "Scratch directory for the databases and run directories (emptied first)")
      ->capture_default_str();
  app.add_option("--flowarrest", settings.program, "The flowarrest program whose status and query are timed")
      ->capture_default_str();
  app.add_flag("--quiet,-q", settings.quiet, "No progress output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  settings.dir = dir;
  try {
    for (long n : runs) flowarrest::campaign_of(n);  // a bad size is refused before any is measured
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  spdlog::set_level(spdlog::level::warn);  // the manager's line per refined point, thousands of them
  try {
    std::vector<flowarrest::Measurement> rows;
    for (long n : runs) rows.push_back(flowarrest::measure(n, settings));
    flowarrest::print_table(rows, settings);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
