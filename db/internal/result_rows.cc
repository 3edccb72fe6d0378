#include "db/internal/result_rows.h"

#include <SQLiteCpp/Column.h>
#include <SQLiteCpp/Exception.h>
#include <SQLiteCpp/Statement.h>
#include <sqlite3.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "db/internal/nullable.h"
#include "db/internal/raw_statement.h"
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

// Columns: mu_s, stress_ratio, pressure, n, status, outcome, t_arrest_tc, measured pairs; a
// state point's runs one after the other, in id order. `runs` is the FROM and WHERE clauses,
// with r the runs and cr the campaign's membership rows. The results' columns come from the
// index that holds them without the summary's JSON, which is most of a result's row.
std::string state_point_rows_sql(const std::string& runs, const std::string& order) {
  return "SELECT r.mu_s, r.stress_ratio, r.pressure, r.n, r.status, res.outcome,"
         " res.t_arrest_tc, " + measured_columns("res.") + " " + runs +
         " ORDER BY " + order;
}

// Led by the state-point index, whose order is the rows' order: sorting them instead takes
// longer than reading them. It walks the runs of every campaign in the file, which in the
// usual file, one campaign or a few that share their runs, are the campaign's own.
const std::string& campaign_state_point_rows_sql() {
  static const std::string sql = state_point_rows_sql(
      "FROM runs r INDEXED BY runs_by_state_point CROSS JOIN campaign_runs cr"
      " LEFT JOIN results res INDEXED BY results_for_state_points ON res.run_id = r.id"
      " WHERE cr.campaign_id = ? AND cr.run_id = r.id",
      "r.mu_s, r.stress_ratio, r.pressure, r.n, r.id");
  return sql;
}

// Led by the boundary's index, whose order (stress ratio, then id) is the rows' order.
const std::string& boundary_state_point_rows_sql() {
  static const std::string sql = state_point_rows_sql(
      "FROM runs r INDEXED BY runs_by_boundary CROSS JOIN campaign_runs cr"
      " LEFT JOIN results res INDEXED BY results_for_state_points ON res.run_id = r.id"
      " WHERE r.mu_s = ?1 AND r.pressure = ?2 AND r.n = ?3 AND cr.campaign_id = ?4 AND cr.run_id = r.id",
      "r.stress_ratio, r.id");
  return sql;
}

// The done runs of a campaign that did not fail, each with its duration, in boundary order.
// Led by the boundary index, which holds the coordinates, the status and the seed: no run's
// row is read, and no result's row either (its columns come from their index and its duration
// from result_durations), only the index entries.
const std::string& done_run_rows_sql() {
  static const std::string sql =
      "SELECT r.mu_s, r.stress_ratio, r.pressure, r.n, r.seed, res.outcome, res.t_arrest_tc, d.duration_tc, " +
      measured_columns("res.") +
      " FROM runs r INDEXED BY runs_by_boundary CROSS JOIN campaign_runs cr"
      " JOIN results res INDEXED BY results_for_state_points ON res.run_id = r.id"
      " LEFT JOIN result_durations d ON d.run_id = r.id"
      " WHERE cr.campaign_id = ? AND cr.run_id = r.id AND r.status = 'done' AND res.outcome <> 'failed'"
      " ORDER BY r.mu_s, r.pressure, r.n, r.stress_ratio, r.seed";
  return sql;
}

BoundaryRunRecord read_done_run(const RawStatement& rows) {
  BoundaryRunRecord run;
  run.at = {rows.real(0), rows.real(1), rows.real(2), rows.integer(3), rows.integer(4)};
  run.outcome = rows.text(5);
  if (!rows.is_null(6)) run.t_arrest_tc = rows.real(6);
  run.duration_tc = rows.nullable(7);
  run.measured.reserve(kMeasuredNames.size());
  for (int column = 8; column < 8 + measured_column_count(); column += 2) {
    run.measured.push_back({rows.nullable(column), rows.nullable(column + 1)});
  }
  return run;
}

// The state points' rows.
class PointRows {
 public:
  PointRows(const SQLite::Database& db, const std::string& sql) : rows_(db, sql) {}

  void bind(int index, double value) { rows_.bind(index, value); }
  void bind(int index, std::int64_t value) { rows_.bind(index, value); }
  bool next() { return rows_.next(); }

  RunCoordinates at() const { return {rows_.real(0), rows_.real(1), rows_.real(2), rows_.integer(3), 0}; }

  PointRun run() const {
    PointRun run;
    run.done = rows_.text(4) == "done";
    if (!run.done) return run;
    run.outcome = rows_.text(5);
    if (!rows_.is_null(6)) run.t_arrest_tc = rows_.real(6);
    run.measured.reserve(kMeasuredNames.size());
    for (int column = 7; column < 7 + measured_column_count(); column += 2) {
      run.measured.push_back({rows_.nullable(column), rows_.nullable(column + 1)});
    }
    return run;
  }

 private:
  RawStatement rows_;
};

// One state point's runs after the other.
std::vector<StatePoint> aggregate_rows(PointRows& rows) {
  std::vector<StatePoint> points;
  RunCoordinates at;
  std::vector<PointRun> point_runs;
  while (rows.next()) {
    const RunCoordinates row_at = rows.at();
    if (!point_runs.empty() && !same_state_point(at, row_at)) {
      points.push_back(aggregate_state_point(at, point_runs));
      point_runs.clear();
    }
    at = row_at;
    point_runs.push_back(rows.run());
  }
  if (!point_runs.empty()) points.push_back(aggregate_state_point(at, point_runs));
  return points;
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
  SQLite::Statement s(db, "INSERT INTO timeseries (run_id, time_tc, phi, mu, p, gdot, I, Z, strain, sxy, Axy, ac)"
                          " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const TimeseriesPoint& point : series) {
    s.bind(1, run_id);
    s.bind(2, point.time_tc);
    s.bind(3, point.phi);
    s.bind(4, point.mu);
    s.bind(5, point.p);
    s.bind(6, point.gdot);
    s.bind(7, point.inertial_number);
    s.bind(8, point.z);
    s.bind(9, point.strain);
    s.bind(10, point.sxy);
    s.bind(11, point.axy);
    s.bind(12, point.anisotropy);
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
  PointRows rows(db, campaign_state_point_rows_sql());
  rows.bind(1, campaign_id);
  return aggregate_rows(rows);
}

std::vector<StatePoint> select_state_points(const SQLite::Database& db, std::int64_t campaign_id,
                                            const Boundary& boundary) {
  PointRows rows(db, boundary_state_point_rows_sql());
  rows.bind(1, boundary.mu_s);
  rows.bind(2, boundary.pressure);
  rows.bind(3, boundary.n);
  rows.bind(4, campaign_id);
  return aggregate_rows(rows);
}

std::vector<BoundaryRunRecord> select_done_runs(const SQLite::Database& db, std::int64_t campaign_id) {
  RawStatement rows(db, done_run_rows_sql());
  rows.bind(1, campaign_id);
  std::vector<BoundaryRunRecord> runs;
  while (rows.next()) runs.push_back(read_done_run(rows));
  return runs;
}

}  // namespace flowarrest::db::internal
