#include "db/internal/dumped_tables.h"

#include <SQLiteCpp/Statement.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string_view>

namespace flowarrest::db::internal {
namespace {

constexpr std::array<std::string_view, 7> kInDependencyOrder = {
    "campaigns", "runs", "campaign_runs", "results", "timeseries", "critical_values", "refinement_points"};

// Written by the migrations that make the schema (the log), kept by triggers as rows go in
// (the run counts of version 3, the run durations of version 5), or filled by the migration
// that introduced them when a dump of an older version is restored.
constexpr std::array<std::string_view, 3> kDerived = {"schema_migrations", "campaign_status_counts", "result_durations"};

template <std::size_t N>
bool listed(const std::array<std::string_view, N>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::vector<std::string> schema_tables(const SQLite::Database& db) {
  SQLite::Statement s(db, "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite\\_%' ESCAPE '\\'");
  std::vector<std::string> names;
  while (s.executeStep()) names.push_back(s.getColumn(0).getString());
  return names;
}

}  // namespace

std::vector<std::string> dumped_tables(const SQLite::Database& db) {
  const std::vector<std::string> present = schema_tables(db);
  for (const std::string& table : present) {
    if (!listed(kInDependencyOrder, table) && !listed(kDerived, table)) {
      throw std::logic_error("table " + table + " is neither dumped nor derived: list it in db/internal/dumped_tables.cc");
    }
  }
  std::vector<std::string> dumped;
  for (std::string_view table : kInDependencyOrder) {
    if (std::find(present.begin(), present.end(), table) != present.end()) dumped.emplace_back(table);
  }
  return dumped;
}

}  // namespace flowarrest::db::internal
