#include <fmt/format.h>
#include <iostream>

#include "cli/query_command.h"
#include "cli/help_text.h"
#include "cli/input_errors.h"
#include "cli/table_format.h"
#include "db/store.h"

namespace flowarrest::cli {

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
  if (!o.children_of.empty()) {
    add("r.parent_run_id = (SELECT id FROM runs WHERE hash = ?)");
    params.push_back(o.children_of);
  }
  if (!o.lineage.empty()) {
    // Up the parent links from the run, and down its children's.
    add("r.id IN (WITH RECURSIVE"
        " up(id) AS (SELECT id FROM runs WHERE hash = ?"
        "   UNION SELECT p.parent_run_id FROM runs p JOIN up ON p.id = up.id WHERE p.parent_run_id IS NOT NULL),"
        " down(id) AS (SELECT id FROM runs WHERE hash = ? UNION SELECT k.id FROM runs k JOIN down ON k.parent_run_id = down.id)"
        " SELECT id FROM up UNION SELECT id FROM down)");
    params.push_back(o.lineage);
    params.push_back(o.lineage);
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
         "res.ac, res.I, r.hash, parent.hash AS parent FROM runs r JOIN campaign_runs cr ON cr.run_id = r.id "
         "JOIN campaigns c ON c.id = cr.campaign_id LEFT JOIN results res ON res.run_id = r.id "
         "LEFT JOIN runs parent ON parent.id = r.parent_run_id" +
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
    if (o.state_points && (!o.children_of.empty() || !o.lineage.empty())) {
      throw std::invalid_argument("--children-of and --lineage list runs, not state points (drop --state-points)");
    }
    for (const auto& [option, hash] : {std::pair{"--children-of", &o.children_of}, {"--lineage", &o.lineage}}) {
      if (!hash->empty() && store.query("SELECT 1 FROM runs WHERE hash = ?", {*hash}).rows.empty()) {
        throw db::StoreError(fmt::format("{}: {}: no run with hash '{}'", o.db_path, option, *hash));
      }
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

void add_query_command(CLI::App& app, QueryCommandOptions& q) {
  CLI::App* query = add_described_subcommand(
      app, "query", "List runs or state points, or run a read-only SQL query",
      "List runs or state points of the results database, or run a read-only SQL query. The database is opened "
      "read-only: a query never changes it.");
  query->add_option("--db", q.db_path, "Results database (SQLite), opened read-only")->required();
  query->add_option("--campaign", q.campaign, "Only this campaign");
  query->add_option("--mu-s", q.mu_s, "Only these friction coefficients");
  query->add_option("--stress-ratio", q.stress_ratio, "Only these tau_a/p_a");
  query->add_option("--outcome", q.outcome, "Only this outcome: arrest, flow, undecided, failed; mixed or pending with --state-points");
  query->add_flag("--state-points", q.state_points, "List state points (aggregated over seeds) instead of runs");
  query->add_option("--children-of", q.children_of, "Only the runs started from this run's final state (its hash)");
  query->add_option("--lineage", q.lineage,
                    "Only this run's protocol path: its parents back to the first, itself, and every run started from it or its descendants");
  query->add_option("--format", q.format, "table, csv or json")->default_str("table");
  query->add_option("--sql", q.sql, "A read-only SQL query (the database is opened read-only; writes fail)");
  query->add_option("--param", q.parameters, "A value bound to the next ? of --sql (repeatable), never spliced");
}

}  // namespace flowarrest::cli
