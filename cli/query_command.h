#pragma once
// `flowarrest query`: the runs or state points of a results database, filtered, or a read-only
// SQL query, as a table, CSV or JSON.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace flowarrest::cli {

struct QueryCommandOptions {
  std::string db_path;
  std::string campaign;
  std::vector<double> mu_s, stress_ratio;
  std::string outcome;
  bool state_points = false;
  std::string children_of;  // a run's hash: the runs started from its final state
  std::string lineage;      // a run's hash: its ancestors, itself and its descendants

  std::string format = "table";
  std::string sql;
  std::vector<std::string> parameters;
};

void add_query_command(CLI::App& app, QueryCommandOptions& options);
// Exit status: 0 done, 2 bad input (missing database, unknown campaign or outcome, bad SQL).
int query_command(const QueryCommandOptions& o);

}  // namespace flowarrest::cli
