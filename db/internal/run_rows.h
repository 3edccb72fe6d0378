#pragma once
// Rows of the runs table as RunRecords.
#include <SQLiteCpp/Column.h>
#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include "db/store.h"

namespace flowarrest::db::internal {

RunStatus parse_status(const std::string& text, const std::string& path);

// "SELECT <campaign_id>, <the run columns> <rest>", with the runs table as r, for read_run.
std::string select_runs_sql(std::string_view campaign_id, std::string_view rest);

RunRecord read_run(const SQLite::Statement& s, const std::string& path);

// Binds mu_s, stress_ratio, pressure, n and seed, in the runs table's column order, to the
// parameters from `first` on.
void bind_coordinates(SQLite::Statement& s, int first, const RunCoordinates& at);

// Adds runs to a campaign inside the caller's transaction, each statement prepared once.
class RunInserter {
 public:
  RunInserter(SQLite::Database& db, std::int64_t campaign_id);
  // The run's id, and whether it was new: a hash already present (in any campaign) is that run,
  // now linked to this campaign too.
  std::pair<std::int64_t, bool> add(const PlannedRun& run);

 private:
  std::int64_t id_of(const std::string& hash);

  SQLite::Database& db_;
  std::int64_t campaign_id_;
  SQLite::Statement insert_, find_, link_;
};

}  // namespace flowarrest::db::internal
