#include <fmt/format.h>
#include <iostream>

#include "campaign/campaign_command.h"
#include "campaign/input_errors.h"
#include "campaign/table_format.h"
#include "db/store.h"

namespace flowarrest {

namespace {

// "(col within 1e-12 of ? OR ...)" for the given values, appending the bounds to the bound
// parameters. A range, unlike abs(col - ?), lets SQLite find the runs from an index on col
// instead of reading every run.
std::string any_of(const std::string& column, const std::vector<double>& values, std::vector<std::string>& params) {
  constexpr double kTolerance = 1e-12;
  std::string clause;
  for (double v : values) {
    clause += (clause.empty() ? "(" : " OR ") + fmt::format("({0} > ? AND {0} < ?)", column);
    params.push_back(fmt::format("{:.17g}", v - kTolerance));
    params.push_back(fmt::format("{:.17g}", v + kTolerance));
  }
  return clause + ")";
}

// The columns the filters apply to, in the runs listing or the state-points view.
struct FilterColumns {
  const char *campaign, *mu_s, *stress_ratio, *outcome;
};

std::string where_clause(const QueryCommandOptions& o, const FilterColumns& c, std::vector<std::string>& params) {
  std::string where;
  auto add = [&](const std::string& clause) { where += (where.empty() ? " WHERE " : " AND ") + clause; };
  if (!o.campaign.empty()) {
    add(fmt::format("{} = ?", c.campaign));
    params.push_back(o.campaign);
  }
  if (!o.mu_s.empty()) add(any_of(c.mu_s, o.mu_s, params));
  if (!o.stress_ratio.empty()) add(any_of(c.stress_ratio, o.stress_ratio, params));
  if (!o.outcome.empty()) {
    add(fmt::format("{} = ?", c.outcome));
    params.push_back(o.outcome);
  }
  return where;
}

std::string filtered_sql(const QueryCommandOptions& o, std::vector<std::string>& params) {
  if (o.state_points) {
    return "SELECT * FROM state_points sp" +
           where_clause(o, {"sp.campaign", "sp.mu_s", "sp.stress_ratio", "sp.outcome"}, params) +
           " ORDER BY sp.campaign, sp.mu_s, sp.pressure, sp.n, sp.stress_ratio";
  }
  return "SELECT r.id, c.name AS campaign, r.mu_s, r.stress_ratio, r.pressure, r.n, r.seed, r.status, "
         "r.attempts, res.outcome, res.t_arrest_tc, res.phi, res.phi_err, res.mu, res.mu_err, res.Z, "
         "res.ac, res.I, r.hash FROM runs r JOIN campaign_runs cr ON cr.run_id = r.id "
         "JOIN campaigns c ON c.id = cr.campaign_id LEFT JOIN results res ON res.run_id = r.id" +
         where_clause(o, {"c.name", "r.mu_s", "r.stress_ratio", "res.outcome"}, params) +
         " ORDER BY c.name, r.mu_s, r.pressure, r.n, r.stress_ratio, r.seed";
}

}  // namespace

int query_command(const QueryCommandOptions& o) {
  return exit_status_of([&] {
    const TableFormat format = parse_table_format(o.format);
    const db::Store store = db::Store::open(o.db_path, db::Store::Mode::kReadOnly);
    if (!o.outcome.empty() && o.outcome != "arrest" && o.outcome != "flow" && o.outcome != "undecided" &&
        o.outcome != "failed" && o.outcome != "mixed" && o.outcome != "pending") {
      throw std::invalid_argument(
          fmt::format("--outcome must be arrest, flow, undecided, failed (runs) or mixed, pending (state points); got '{}'",
                      o.outcome));
    }
    if (!o.campaign.empty() && !store.find_campaign(o.campaign)) {
      throw db::StoreError(fmt::format("{}: no campaign named '{}'", o.db_path, o.campaign));
    }
    std::vector<std::string> params = o.parameters;
    const std::string sql = o.sql.empty() ? filtered_sql(o, params) : o.sql;
    const db::Store::Table t = store.query(sql, params);
    print_table(std::cout, TextTable{t.columns, t.rows}, format);
    return 0;
  });
}

void add_campaign_commands(CLI::App& app, CampaignCommandOptions& o, QueryCommandOptions& q) {
  CLI::App* campaign = app.add_subcommand("campaign", "Phase-diagram campaigns recorded in SQLite");
  campaign->require_subcommand(1);
  CLI::App* launch = campaign->add_subcommand(
      "launch", "Plan and run a campaign (JSON config, documented in README.md); relaunching reuses every run already done");
  launch->add_option("CONFIG", o.config_path, "Campaign config (JSON)")->required();
  CLI::App* resume = campaign->add_subcommand(
      "resume", "Continue a stopped or killed campaign exactly where it stopped; running runs restart from their checkpoints "
                "(a Slurm campaign with the Slurm settings of its launch, collecting the tasks still in Slurm)");
  CLI::App* status = campaign->add_subcommand(
      "status", "Counts per status (and a Slurm campaign's array tasks pending and running), the bracket per mu_s and an ETA");
  for (CLI::App* sub : {launch, resume, status}) {
    sub->add_option("--db", o.db_path, "Results database (SQLite); run directories go next to it in DB.runs/")
        ->required();
  }
  for (CLI::App* sub : {resume, status}) {
    sub->add_option("--campaign", o.campaign, "Campaign name (needed when the database holds several)");
  }
  CLI::App* sync = campaign->add_subcommand(
      "sync", "For a Slurm campaign: record the tasks that have finished, submit what the next round needs, and "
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

  CLI::App* query = app.add_subcommand(
      "query", "List runs or state points of the results database, or run a read-only SQL query");
  query->add_option("--db", q.db_path, "Results database (SQLite), opened read-only")->required();
  query->add_option("--campaign", q.campaign, "Only this campaign");
  query->add_option("--mu-s", q.mu_s, "Only these friction coefficients");
  query->add_option("--stress-ratio", q.stress_ratio, "Only these tau_a/p_a");
  query->add_option("--outcome", q.outcome, "Only this outcome: arrest, flow, undecided, failed; mixed or pending with --state-points");
  query->add_flag("--state-points", q.state_points, "List state points (aggregated over seeds) instead of runs");
  query->add_option("--format", q.format, "table, csv or json")->default_str("table");
  query->add_option("--sql", q.sql, "A read-only SQL query (the database is opened read-only; writes fail)");
  query->add_option("--param", q.parameters, "A value bound to the next ? of --sql (repeatable), never spliced");
}

}  // namespace flowarrest
