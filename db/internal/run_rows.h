#pragma once
// Rows of the runs table as RunRecords.
#include <SQLiteCpp/Column.h>
#include <SQLiteCpp/Statement.h>

#include <string>
#include <string_view>

#include "db/store.h"

namespace flowarrest::db::internal {

RunStatus parse_status(const std::string& text, const std::string& path);

// "SELECT <campaign_id>, <the run columns> <rest>", with the runs table as r, for read_run.
std::string select_runs_sql(std::string_view campaign_id, std::string_view rest);

RunRecord read_run(const SQLite::Statement& s, const std::string& path);

}  // namespace flowarrest::db::internal
