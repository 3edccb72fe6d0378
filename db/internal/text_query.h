#pragma once
// One read-only SQL statement with bound parameters, every value returned as text.
#include <sqlite3.h>

#include <string>
#include <vector>

#include "db/store.h"

namespace flowarrest::db::internal {

// Parameters are bound as text (never spliced into the SQL); SQLite's type affinity converts
// them where they meet a numeric column. Values: NULL as "", INTEGER in decimal, REAL as the
// shortest text that reads back as the same double, TEXT and BLOB as their bytes.
// Refuses several statements and a wrong number of parameters. Writes are refused by SQLite
// itself, the connection being read-only.
Store::Table run_text_query(sqlite3* db, const std::string& path, const std::string& sql,
                            const std::vector<std::string>& parameters);

}  // namespace flowarrest::db::internal
