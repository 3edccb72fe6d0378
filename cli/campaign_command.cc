#include "cli/campaign_command.h"
#include "cli/help_text.h"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <optional>
#include <regex>
#include <spdlog/spdlog.h>

#include "campaign/campaign_config.h"
#include "campaign/campaign_manager.h"
#include "cli/input_errors.h"
#include "cli/run_command.h"
#include "analysis/bracket.h"
#include "campaign/slurm_executor.h"
#include "campaign/worker_record.h"
#include "cli/table_format.h"
#include "db/store.h"
#include "engine/run.h"
#include "engine/run_config.h"
#include "reports/critical_table.h"

namespace flowarrest::cli {

// A campaign by name, or the only one in the database.
std::int64_t resolve_campaign(const db::Store& store, const std::string& db_path, const std::string& name) {
  if (!name.empty()) {
    if (auto id = store.find_campaign(name)) return *id;
    throw db::StoreError(fmt::format("{}: no campaign named '{}'", db_path, name));
  }
  const auto names = store.campaign_names();
  if (names.size() == 1) return *store.find_campaign(names.front());
  if (names.empty()) throw db::StoreError(fmt::format("{}: holds no campaign yet", db_path));
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw db::StoreError(fmt::format("{}: holds several campaigns ({}): choose one with --campaign", db_path, list));
}

namespace {

std::atomic<bool> g_campaign_stop{false};

extern "C" void request_campaign_stop(int signal) {
  g_campaign_stop.store(true);
  std::signal(signal, SIG_DFL);
}

// The campaign commands print the shared critical-value table (reports/) as aligned text.
TextTable critical_value_table(const std::vector<db::CriticalValueRecord>& records) {
  const reports::DisplayTable t = reports::display_table(reports::build_critical_table(records));
  return TextTable{t.columns, t.rows};
}

// One manager per database: the lock is held (flock) for the manager's lifetime and released
// by the kernel however it ends.
class ManagerLock {
 public:
  explicit ManagerLock(const std::string& db_path) : path_(db_path + ".lock") {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);  // workers must not inherit it
    if (fd_ < 0) throw db::StoreError(fmt::format("{}: cannot create the manager lock {}", db_path, path_));
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw db::StoreError(fmt::format("{}: another campaign manager is running on this database", db_path));
    }
  }
  ~ManagerLock() { ::close(fd_); }
  ManagerLock(const ManagerLock&) = delete;
  ManagerLock& operator=(const ManagerLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

std::string self_program() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

CampaignOptions campaign_options(const CampaignCommandOptions& o) {
  CampaignOptions options;
  options.workers = o.workers;
  options.show_progress = !o.quiet;
  options.stop_requested = &g_campaign_stop;
  options.program = self_program();
  return options;
}

// How to go on after the manager stopped on an error once the campaign was under way.
std::string resume_hint(const CampaignConfig& config, const std::string& db_path) {
  return fmt::format("campaign '{}' stopped, nothing recorded is lost; once that is fixed, continue with: "
                     "flowarrest campaign resume --db {}",
                     config.name, db_path);
}

int report_outcome(db::Store& store, std::int64_t id, const CampaignConfig& config, const CampaignCommandOptions& o,
                   const CampaignOutcome& outcome) {
  if (!outcome.stopped_by.empty()) {
    std::cerr << fmt::format("error: {}; {}\n", outcome.stopped_by, resume_hint(config, o.db_path));
    return 1;
  }
  if (outcome.interrupted) {
    std::cerr << fmt::format("campaign '{}' interrupted; continue with: flowarrest campaign resume --db {}\n",
                             config.name, o.db_path);
    return 3;
  }
  std::cout << fmt::format("campaign '{}': {} runs done, {} failed\n", config.name, outcome.runs_done,
                           outcome.runs_failed);
  if (outcome.wall_seconds > 0 && outcome.workers > 0 && outcome.worker_cpu_seconds > 0) {
    const double busy = outcome.worker_cpu_seconds / (outcome.workers * outcome.wall_seconds);
    const double overhead = outcome.worker_cpu_seconds > 0 ? outcome.manager_cpu_seconds / outcome.worker_cpu_seconds : 0;
    std::cout << fmt::format(
        "pool: {} workers busy {:.1f}% of {:.0f} s wall (runs' CPU {:.0f} s); manager CPU {:.2f} s, {:.2f}% of the "
        "runs' CPU\n",
        outcome.workers, 100 * busy, outcome.wall_seconds, outcome.worker_cpu_seconds, outcome.manager_cpu_seconds,
        100 * overhead);
  }
  std::cout << "\n";
  print_table(std::cout, critical_value_table(store.critical_values(id)), TableFormat::kTable);
  return 0;
}

void stop_on_signals() {
  std::signal(SIGTERM, request_campaign_stop);
  std::signal(SIGINT, request_campaign_stop);
}

// An error once the campaign is under way (a full disk, a database that can no longer be
// written) is not bad input: status 1, as for a run that fails once started.
int run_and_report(db::Store& store, std::int64_t id, const CampaignConfig& config, const CampaignCommandOptions& o) {
  const CampaignOptions options = campaign_options(o);
  stop_on_signals();
  CampaignOutcome outcome;
  try {
    outcome = run_campaign(store, id, config, campaign_work_dir(o.db_path), options);
  } catch (const std::exception& e) {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    std::cerr << fmt::format("error: {}; {}\n", what, resume_hint(config, o.db_path));
    return 1;
  }
  return report_outcome(store, id, config, o, outcome);
}

// A launch killed between recording its campaign and planning its initial grid leaves a
// campaign without runs, which would otherwise "finish" at once. Only then: a campaign with
// runs goes on as it was planned, also under a build whose runs hash otherwise (planning
// again would give its state points a second set of seeds).
void plan_if_never_planned(db::Store& store, std::int64_t id, const CampaignConfig& config,
                           const std::string& db_path) {
  const db::StatusCounts c = store.counts(id);
  if (c.queued + c.running + c.done + c.failed + c.lost == 0) plan_campaign(store, config, campaign_work_dir(db_path));
}

// Resume and sync continue a campaign: they never make a database of an empty file.
void require_existing_database(const std::string& db_path) {
  if (!std::filesystem::exists(db_path)) throw db::StoreError(fmt::format("{}: no such database", db_path));
  std::error_code ec;
  if (std::filesystem::is_regular_file(db_path, ec) && std::filesystem::file_size(db_path, ec) == 0 && !ec) {
    throw db::StoreError(fmt::format("{}: not a flowarrest database (empty): no campaign to continue", db_path));
  }
}

// A time limit in one of sbatch's forms (M, M:S, H:M:S, D-H, D-H:M, D-H:M:S), in seconds.
std::optional<long> slurm_time_seconds(const std::string& t) {
  static const std::regex form(R"((?:(\d+)-)?(\d+)(?::(\d+))?(?::(\d+))?)");
  std::smatch m;
  if (!std::regex_match(t, m, form)) return std::nullopt;
  auto part = [&](int k) { return m[k].matched ? std::stol(m[k].str()) : 0L; };
  if (m[1].matched) return ((part(1) * 24 + part(2)) * 60 + part(3)) * 60 + part(4);  // D-H[:M[:S]]
  if (m[4].matched) return (part(2) * 60 + part(3)) * 60 + part(4);                    // H:M:S
  return part(2) * 60 + part(3);                                                       // M[:S]
}

SlurmSettings slurm_settings(const CampaignCommandOptions& o, const CampaignConfig& config) {
  if (!o.time_limit.empty()) {
    const auto seconds = slurm_time_seconds(o.time_limit);
    if (!seconds) {
      throw std::invalid_argument(fmt::format(
          "campaign launch: --time '{}': not a Slurm time limit (MM, HH:MM:SS or D-HH:MM:SS)", o.time_limit));
    }
    // A task warned at its start would be cut again and again before its run gets anywhere.
    if (*seconds <= o.term_before) {
      throw std::invalid_argument(fmt::format(
          "campaign launch: --term-before {} s is not less than --time '{}' ({} s)", o.term_before, o.time_limit,
          *seconds));
    }
  }
  if (!sbatch_on_path()) {
    throw std::invalid_argument("campaign launch: --executor slurm: sbatch is not on PATH");
  }
  SlurmSettings s;
  s.partition = o.partition;
  s.time_limit = o.time_limit;
  s.array_max = o.array_max;
  s.runs_per_task = o.runs_per_task;
  s.sbatch_args = o.sbatch_args;
  s.signal_seconds = o.term_before;
  s.program = o.worker_program.empty() ? self_program() : std::filesystem::absolute(o.worker_program).string();
  s.job_name = "flowarrest-" + config.name;
  return s;
}

// Slurm's own failures (sbatch refusing a job, slurmctld down) are not bad input: exit 1.
template <class Body>
int with_slurm_errors(Body&& body) {
  try {
    return body();
  } catch (const SlurmError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

void print_submitted(const SlurmExecutor& slurm, const db::StatusCounts& c, const std::string& db_path) {
  std::string jobs;
  for (std::int64_t id : slurm.job_ids()) jobs += (jobs.empty() ? "" : ", ") + std::to_string(id);
  std::cout << fmt::format("runs: {} queued, {} running in Slurm (jobs {}), {} done, {} failed\n", c.queued,
                           c.running, jobs.empty() ? "none" : jobs, c.done, c.failed);
  std::cout << fmt::format("collect and submit the next rounds with: flowarrest campaign sync --db {}\n", db_path);
}

int run_on_slurm(db::Store& store, std::int64_t id, const CampaignConfig& config, const CampaignCommandOptions& o,
                 const SlurmSettings& settings) {
  return with_slurm_errors([&] {
    SlurmExecutor slurm(campaign_work_dir(o.db_path), settings);
    const CampaignOptions options = campaign_options(o);
    if (o.detach) {
      if (sync_campaign(slurm, store, id, config, options)) {
        CampaignOutcome done;
        done.runs_done = store.counts(id).done;
        done.runs_failed = store.counts(id).failed;
        return report_outcome(store, id, config, o, done);
      }
      print_submitted(slurm, store.counts(id), o.db_path);
      return 0;
    }
    stop_on_signals();
    CampaignOutcome outcome = run_campaign_with(slurm, store, id, config, options, o.poll_seconds);
    if (outcome.interrupted) {
      std::cerr << fmt::format("campaign '{}': manager stopped; its Slurm tasks go on. Collect them with: "
                               "flowarrest campaign sync --db {} (or resume)\n",
                               config.name, o.db_path);
      return 3;
    }
    return report_outcome(store, id, config, o, outcome);
  });
}

// The particle-steps of the initial grid (refinement adds to it).
double grid_particle_steps(const CampaignConfig& c) {
  double total = 0;
  for (long n : c.sweep.n) {
    const RunConfig run = parse_run_config(run_spec(c, c.sweep.mu_s[0], 0, c.sweep.pressure[0], n, 1).dump(), c.file);
    total += static_cast<double>(n) * static_cast<double>(run.steps);
  }
  return total * static_cast<double>(c.sweep.mu_s.size() * c.sweep.stress_ratio.size() * c.sweep.pressure.size() *
                                     c.sweep.seeds);
}

// A bad start found by --check is bad input, named as the campaign's base field.
template <class Body>
int with_start_errors(const std::string& file, Body&& body) {
  try {
    return body();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    const auto field = start_error_field(e);
    if (!field) throw;
    throw ConfigError(file, field->empty() ? "base" : "base." + *field, e.what());
  }
}

// launch --check: the config is already valid in every run it plans; what remains is whether
// the runs start. One run of each size, at the largest stress, takes its first steps.
int check_campaign(const CampaignConfig& c) {
  const SweepSpec& s = c.sweep;
  const double ratio = *std::max_element(s.stress_ratio.begin(), s.stress_ratio.end());
  const double pressure = *std::max_element(s.pressure.begin(), s.pressure.end());
  for (long n : s.n) {
    const RunConfig run = parse_run_config(run_spec(c, s.mu_s[0], ratio, pressure, n, 1).dump(), c.file);
    if (const auto failure = check_first_steps(run, kCheckSteps)) {
      std::cerr << fmt::format("error: {}: a run at N = {}, tau_a/p_a = {:g}, p_a = {:g} fails: {}\n", c.file, n,
                               ratio, pressure, *failure);
      return 1;
    }
  }
  const std::size_t runs = s.mu_s.size() * s.stress_ratio.size() * s.pressure.size() * s.n.size() * s.seeds;
  std::cout << fmt::format(
      "{}: ok: {} runs in the initial grid, at most {:.3g} particle-steps, and up to {} refined state points of {} "
      "seeds per boundary; the first {} steps of a run at each N checked; nothing written\n",
      c.file, runs, grid_particle_steps(c), c.refinement.max_points, c.refinement.seeds, kCheckSteps);
  return 0;
}

}  // namespace

int campaign_launch(const CampaignCommandOptions& o) {
  return exit_status_of([&] {
    const CampaignConfig config = load_campaign_config(o.config_path);
    if (o.check) return with_start_errors(config.file, [&] { return check_campaign(config); });
    if (o.executor != "slurm" && o.detach) throw std::invalid_argument("campaign launch: --detach needs --executor slurm");
    const std::optional<SlurmSettings> slurm =
        o.executor == "slurm" ? std::optional<SlurmSettings>(slurm_settings(o, config)) : std::nullopt;
    ManagerLock lock(o.db_path);
    db::Store store = db::Store::open(o.db_path);
    const std::int64_t id = plan_campaign(store, config, campaign_work_dir(o.db_path));
    const auto work_dir = campaign_work_dir(o.db_path);
    if (!slurm) {
      if (has_slurm_settings(work_dir)) std::filesystem::remove(work_dir / "slurm" / "settings.json");
      return run_and_report(store, id, config, o);
    }
    save_slurm_settings(work_dir, *slurm);
    return run_on_slurm(store, id, config, o, *slurm);
  });
}

int campaign_resume(const CampaignCommandOptions& o) {
  return exit_status_of([&] {
    require_existing_database(o.db_path);
    ManagerLock lock(o.db_path);
    db::Store store = db::Store::open(o.db_path);
    const std::int64_t id = resolve_campaign(store, o.db_path, o.campaign);
    const CampaignConfig config =
        parse_campaign_config(store.campaign_config(id), o.db_path + " (campaign config)");
    plan_if_never_planned(store, id, config, o.db_path);
    const auto work_dir = campaign_work_dir(o.db_path);
    if (has_slurm_settings(work_dir)) return run_on_slurm(store, id, config, o, load_slurm_settings(work_dir));
    return run_and_report(store, id, config, o);
  });
}

int campaign_sync(const CampaignCommandOptions& o) {
  return exit_status_of([&] {
    require_existing_database(o.db_path);
    const auto work_dir = campaign_work_dir(o.db_path);
    if (!has_slurm_settings(work_dir)) {
      throw std::invalid_argument(fmt::format(
          "{}: not a Slurm campaign (launch it with --executor slurm); a local one continues with campaign resume",
          o.db_path));
    }
    std::optional<ManagerLock> lock;
    try {
      lock.emplace(o.db_path);
    } catch (const db::StoreError& e) {  // a manager is at work: nothing for this sync to do
      std::cerr << "campaign sync: " << e.what() << "; nothing done\n";
      return 0;
    }
    db::Store store = db::Store::open(o.db_path);
    const std::int64_t id = resolve_campaign(store, o.db_path, o.campaign);
    const CampaignConfig config =
        parse_campaign_config(store.campaign_config(id), o.db_path + " (campaign config)");
    plan_if_never_planned(store, id, config, o.db_path);
    CampaignCommandOptions detached = o;
    detached.detach = true;
    return run_on_slurm(store, id, config, detached, load_slurm_settings(work_dir));
  });
}

int campaign_status(const CampaignCommandOptions& o) {
  return exit_status_of([&] {
    const db::Store store = db::Store::open(o.db_path, db::Store::Mode::kReadOnly);
    const std::int64_t id = resolve_campaign(store, o.db_path, o.campaign);
    const db::StatusCounts c = store.counts(id);
    // The index that holds the results' columns without their summaries: a tenth of the pages.
    const auto table = store.query(
        "SELECT count(*), avg(r.wall_seconds) FROM campaign_runs cr"
        " JOIN results r INDEXED BY results_for_state_points ON r.run_id = cr.run_id WHERE cr.campaign_id = ?",
        {std::to_string(id)});
    const double mean_wall = table.rows.empty() || table.rows[0][1].empty() ? 0 : std::stod(table.rows[0][1]);
    std::cout << fmt::format("runs: {} queued, {} running, {} done, {} failed, {} lost\n", c.queued, c.running,
                             c.done, c.failed, c.lost);
    const auto work_dir = campaign_work_dir(o.db_path);
    if (has_slurm_settings(work_dir)) {
      try {
        const SlurmExecutor slurm(work_dir, load_slurm_settings(work_dir));
        const SlurmQueueCounts q = slurm.queue_counts();
        std::cout << fmt::format("slurm: {} array tasks pending, {} running{} in {} jobs\n", q.pending, q.running,
                                 q.other ? fmt::format(", {} in other states", q.other) : "", slurm.job_ids().size());
        std::vector<std::string> hashes;
        for (const auto& run : store.runs(id)) hashes.push_back(run.hash);
        const NodeTally tally = tally_nodes(work_dir, hashes);
        std::string nodes;
        for (const auto& [node, runs] : tally.runs_by_node) {
          nodes += fmt::format("{}{} ({} runs)", nodes.empty() ? "" : ", ", node.empty() ? "outside Slurm" : node, runs);
        }
        if (!nodes.empty()) std::cout << fmt::format("nodes: {}; {} runs in a requeued task\n", nodes, tally.requeued);
      } catch (const SlurmError& e) {
        std::cout << "slurm: cannot tell (" << e.what() << ")\n";
      }
    }
    if (mean_wall > 0 && c.queued + c.running > 0) {
      std::cout << fmt::format("ETA: about {:.0f} s of single-core work left ({:.1f} s a run so far)\n",
                               mean_wall * static_cast<double>(c.queued + c.running), mean_wall);
    }
    std::cout << "\n";
    // Estimated live from the state points so far: a running campaign's brackets move.
    print_table(std::cout, critical_value_table(analysis::estimate_critical_values(store.state_points(id))),
                TableFormat::kTable);
    return 0;
  });
}

void add_campaign_commands(CLI::App& app, CampaignCommandOptions& o) {
  CLI::App* campaign = app.add_subcommand("campaign", "Phase-diagram campaigns recorded in SQLite");
  campaign->require_subcommand(1);
  CLI::App* launch = add_described_subcommand(
      *campaign, "launch", "Plan and run a campaign from its JSON config",
      "Plan and run a campaign (JSON config, documented in README.md); relaunching reuses every run already done");
  launch->add_option("CONFIG", o.config_path, "Campaign config (JSON)")->required();
  CLI::App* resume = add_described_subcommand(
      *campaign, "resume", "Continue a stopped or killed campaign where it stopped",
      "Continue a stopped or killed campaign exactly where it stopped; running runs restart from their checkpoints "
                "(a Slurm campaign with the Slurm settings of its launch, collecting the tasks still in Slurm)");
  CLI::App* status = add_described_subcommand(
      *campaign, "status", "Run counts, brackets and an ETA of a campaign",
      "Counts per status (and a Slurm campaign's array tasks pending and running), the bracket per mu_s and an ETA");
  for (CLI::App* sub : {launch, resume, status}) {
    sub->add_option("--db", o.db_path, "Results database (SQLite); run directories go next to it in DB.runs/")
        ->required();
  }
  for (CLI::App* sub : {resume, status}) {
    sub->add_option("--campaign", o.campaign, "Campaign name (needed when the database holds several)");
  }
  CLI::App* sync = add_described_subcommand(
      *campaign, "sync", "Record a Slurm campaign's finished tasks and submit the next round",
      "For a Slurm campaign: record the tasks that have finished, submit what the next round needs, and "
              "return (safe to repeat, or to run from cron)");
  sync->add_option("--db", o.db_path, "Results database (SQLite) of a campaign launched with --executor slurm")
      ->required();
  sync->add_option("--campaign", o.campaign, "Campaign name (needed when the database holds several)");
  sync->add_flag("--quiet,-q", o.quiet, "No progress output");
  for (CLI::App* sub : {launch, resume}) {
    sub->add_option("--workers", o.workers, "Worker processes (default: the config's, else one per core)")
        ->check(CLI::Range(1, 4096));
    sub->add_flag("--quiet,-q", o.quiet, "No progress output");
    sub->add_option("--poll", o.poll_seconds, "Slurm: seconds between polls of squeue (0.01 to 3600)")
        ->default_str("10")
        ->check(CLI::Range(0.01, 3600.0));
  }
  launch->add_option("--executor", o.executor, "local (a process pool on this machine) or slurm (job arrays)")
      ->default_str("local")
      ->check(CLI::IsMember({"local", "slurm"}));
  launch->add_option("--partition", o.partition, "Slurm partition (default: the cluster's)");
  launch->add_option("--time", o.time_limit,
                     "Slurm time limit of each array task, as sbatch takes it (MM, HH:MM:SS, D-HH:MM:SS, ...); runs "
                     "cut off by it resume from their checkpoints in the next round");
  launch->add_option("--array-max", o.array_max, "Slurm: tasks of one array running at once (%K); 0: no limit")
      ->check(CLI::Range(0, 1000000));
  launch->add_option("--runs-per-task", o.runs_per_task, "Slurm: runs one array task does in turn")
      ->default_str("1")
      ->check(CLI::Range(1, 1000000));
  launch->add_option("--term-before", o.term_before,
                     "Slurm: seconds before the time limit at which a task is sent SIGTERM to checkpoint")
      ->default_str("120")
      ->check(CLI::Range(0, 86400));
  launch->add_option("--sbatch-arg", o.sbatch_args,
                     "Slurm: an extra sbatch argument, as --sbatch-arg=--mem=2G (repeatable; passed as it is)")
      ->allow_extra_args(false);
  launch->add_option("--worker-program", o.worker_program,
                     "Slurm: the flowarrest binary the array tasks run, as the nodes see it (default: this one)");
  launch->add_flag("--check", o.check,
                   "Check the config without running it: validate every run it plans, build one start of "
                   "each N and take its first steps, and print the plan's size; writes nothing, not even --db");
  launch->add_flag("--detach", o.detach,
                   "Slurm: submit the first round and return; `campaign sync` collects and submits the rest");
}

}  // namespace flowarrest::cli
