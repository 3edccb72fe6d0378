#pragma once
// Rows of the results and timeseries tables, and the state points and done runs built from them. The
// column lists follow kMeasuredNames: a pair <name>, <name>_err per measured observable.
#include <SQLiteCpp/Database.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "db/store.h"

namespace flowarrest::db::internal {

void insert_result(SQLite::Database& db, std::int64_t run_id, const ResultRecord& result);
void insert_series(SQLite::Database& db, std::int64_t run_id,
                   const std::vector<TimeseriesPoint>& series);
std::optional<ResultRecord> select_result(const SQLite::Database& db, std::int64_t run_id);

// The campaign's runs grouped by (mu_s, stress_ratio, pressure, n), in that order.
std::vector<StatePoint> select_state_points(const SQLite::Database& db, std::int64_t campaign_id);
// One boundary's, in stress-ratio order.
std::vector<StatePoint> select_state_points(const SQLite::Database& db, std::int64_t campaign_id,
                                            const Boundary& boundary);

// The campaign's done runs whose outcome is not failed, ordered by (mu_s, pressure, n,
// stress_ratio, seed).
std::vector<BoundaryRunRecord> select_done_runs(const SQLite::Database& db, std::int64_t campaign_id);

}  // namespace flowarrest::db::internal
