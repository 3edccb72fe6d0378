#include "db/internal/result_rows.h"

#include <SQLiteCpp/Column.h>
#include <SQLiteCpp/Statement.h>

#include "db/internal/nullable.h"
#include "db/internal/state_point_aggregate.h"

namespace flowarrest::db::internal {
namespace {

// "phi, phi_err, mu, mu_err, ..." with an optional table prefix.
std::string measured_columns(const std::string& prefix = "") {
  std::string columns;
  for (const std::string& name : kMeasuredNames) {
    if (!columns.empty()) columns += ", ";
    columns += prefix + name + ", " + prefix + name + "_err";
  }
  return columns;
}

std::string placeholders(std::size_t count) {
  std::string text;
  for (std::size_t i = 0; i < count; ++i) text += i == 0 ? "?" : ", ?";
  return text;
}

int measured_column_count() { return 2 * static_cast<int>(kMeasuredNames.size()); }

// Reads the (mean, error) pairs starting at `first_column`.
std::vector<Measured> read_measured(const SQLite::Statement& s, int first_column) {
  std::vector<Measured> measured;
  const int end = first_column + measured_column_count();
  for (int column = first_column; column < end; column += 2) {
    measured.push_back({nullable_double(s, column), nullable_double(s, column + 1)});
  }
  return measured;
}

bool same_state_point(const RunCoordinates& a, const RunCoordinates& b) {
  return a.mu_s == b.mu_s && a.stress_ratio == b.stress_ratio && a.pressure == b.pressure &&
         a.n == b.n;
}

// Columns: mu_s, stress_ratio, pressure, n, status, outcome, t_arrest_tc, measured pairs.
const std::string& state_point_rows_sql() {
  static const std::string sql =
      "SELECT r.mu_s, r.stress_ratio, r.pressure, r.n, r.status, res.outcome,"
      " res.t_arrest_tc, " + measured_columns("res.") +
      " FROM campaign_runs cr JOIN runs r ON r.id = cr.run_id"
      " LEFT JOIN results res ON res.run_id = r.id"
      " WHERE cr.campaign_id = ?"
      " ORDER BY r.mu_s, r.stress_ratio, r.pressure, r.n, r.id";
  return sql;
}

PointRun read_point_run(const SQLite::Statement& s) {
  PointRun run;
  run.done = s.getColumn(4).getString() == "done";
  if (!run.done) return run;
  run.outcome = s.isColumnNull(5) ? "" : s.getColumn(5).getString();
  run.t_arrest_tc = optional_double(s, 6);
  run.measured = read_measured(s, 7);
  return run;
}

}  // namespace

void insert_result(SQLite::Database& db, std::int64_t run_id, const ResultRecord& result) {
  static const std::string sql =
      "INSERT INTO results (run_id, outcome, t_arrest_tc, " + measured_columns() +
      ", strain, steps, wall_seconds, summary_json) VALUES (" +
      placeholders(7 + kMeasuredNames.size() * 2) + ")";
  SQLite::Statement s(db, sql);
  int i = 1;
  s.bind(i++, run_id);
  s.bind(i++, result.outcome);
  bind_optional(s, i++, result.t_arrest_tc);
  for (const Measured& m : result.measured) {
    s.bind(i++, m.mean);
    s.bind(i++, m.error);
  }
  s.bind(i++, result.strain);
  s.bind(i++, result.steps);
  s.bind(i++, result.wall_seconds);
  s.bind(i++, result.summary_json);
  s.exec();
}

void insert_series(SQLite::Database& db, std::int64_t run_id,
                   const std::vector<TimeseriesPoint>& series) {
  SQLite::Statement s(db, "INSERT INTO timeseries (run_id, time_tc, phi, mu, p, gdot, I, Z)"
                          " VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  for (const TimeseriesPoint& point : series) {
    s.bind(1, run_id);
    s.bind(2, point.time_tc);
    s.bind(3, point.phi);
    s.bind(4, point.mu);
    s.bind(5, point.p);
    s.bind(6, point.gdot);
    s.bind(7, point.inertial_number);
    s.bind(8, point.z);
    s.exec();
    s.reset();
  }
}

std::optional<ResultRecord> select_result(const SQLite::Database& db, std::int64_t run_id) {
  static const std::string sql = "SELECT outcome, t_arrest_tc, " + measured_columns() +
                                 ", strain, steps, wall_seconds, summary_json"
                                 " FROM results WHERE run_id = ?";
  SQLite::Statement s(db, sql);
  s.bind(1, run_id);
  if (!s.executeStep()) return std::nullopt;
  ResultRecord r;
  r.outcome = s.getColumn(0).getString();
  r.t_arrest_tc = optional_double(s, 1);
  r.measured = read_measured(s, 2);
  const int next = 2 + measured_column_count();
  r.strain = s.getColumn(next).getDouble();
  r.steps = s.getColumn(next + 1).getInt64();
  r.wall_seconds = s.getColumn(next + 2).getDouble();
  r.summary_json = s.getColumn(next + 3).getString();
  return r;
}

std::vector<StatePoint> select_state_points(const SQLite::Database& db,
                                            std::int64_t campaign_id) {
  SQLite::Statement s(db, state_point_rows_sql());
  s.bind(1, campaign_id);
  std::vector<StatePoint> points;
  RunCoordinates at;
  std::vector<PointRun> point_runs;
  while (s.executeStep()) {
    const RunCoordinates row_at{s.getColumn(0).getDouble(), s.getColumn(1).getDouble(),
                                s.getColumn(2).getDouble(), s.getColumn(3).getInt64(), 0};
    if (!point_runs.empty() && !same_state_point(at, row_at)) {
      points.push_back(aggregate_state_point(at, point_runs));
      point_runs.clear();
    }
    at = row_at;
    point_runs.push_back(read_point_run(s));
  }
  if (!point_runs.empty()) points.push_back(aggregate_state_point(at, point_runs));
  return points;
}

}  // namespace flowarrest::db::internal
