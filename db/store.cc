#include "db/store.h"

#include <SQLiteCpp/Column.h>
#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

#include "db/internal/connection.h"
#include "db/internal/critical_value_rows.h"
#include "db/internal/result_rows.h"
#include "db/internal/run_rows.h"
#include "db/internal/schema.h"
#include "db/internal/store_error.h"
#include "db/internal/text_query.h"

namespace flowarrest::db {

using internal::parse_status;
using internal::read_run;
using internal::select_runs_sql;
using internal::store_error;

namespace {

constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";
constexpr const char* kInterrupted = Store::kRequeuedAfterManagerStopped;
constexpr std::int64_t kNoLimit = -1;  // SQLite's LIMIT -1

}  // namespace

struct Store::Impl {
  Impl(const std::string& file, Mode m, SQLite::Database database)
      : path(file), mode(m), db(std::move(database)) {}

  template <typename Body>
  auto guarded(Body&& body) const {
    return internal::guarded(path, std::forward<Body>(body));
  }

  // A transition that changed no row names the reason: the run is missing or already done.
  void require_changed(int changes, std::int64_t run_id, const std::string& action) const {
    if (changes > 0) return;
    SQLite::Statement s(db, "SELECT status FROM runs WHERE id = ?");
    s.bind(1, run_id);
    if (!s.executeStep()) throw store_error(path, "no run with id " + std::to_string(run_id));
    throw store_error(path, "cannot " + action + " run " + std::to_string(run_id) +
                                ": it is " + s.getColumn(0).getString());
  }

  // Led by the status index, so that a page of the queue costs the same in a campaign of 10^5
  // runs, most of them done, as in a small one.
  std::vector<RunRecord> runs_with_status(std::int64_t campaign_id, RunStatus status, std::int64_t after_run_id,
                                          std::int64_t limit) const {
    return guarded([&] {
      SQLite::Statement s(db, select_runs_sql("cr.campaign_id",
                                              "FROM runs r INDEXED BY runs_by_status CROSS JOIN campaign_runs cr"
                                              " WHERE r.status = ?2 AND r.id > ?3"
                                              " AND cr.campaign_id = ?1 AND cr.run_id = r.id"
                                              " ORDER BY r.id LIMIT ?4"));
      s.bind(1, campaign_id);
      s.bind(2, to_string(status));
      s.bind(3, after_run_id);
      s.bind(4, limit);
      std::vector<RunRecord> records;
      while (s.executeStep()) records.push_back(read_run(s, path));
      return records;
    });
  }

  std::string path;
  Mode mode;
  SQLite::Database db;
};

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::~Store() = default;
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;

int Store::schema_version() { return internal::current_schema_version(); }

Store Store::open(const std::string& path, Mode mode) {
  const bool writable = mode == Mode::kReadWrite;
  return Store(std::make_unique<Impl>(path, mode, internal::open_database(path, writable)));
}

std::int64_t Store::create_or_get_campaign(const std::string& name,
                                           const std::string& config_json) {
  return impl_->guarded([&] {
    SQLite::Transaction transaction(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement upsert(impl_->db,
                             std::string("INSERT INTO campaigns (name, config_json) VALUES (?, ?)"
                                         " ON CONFLICT (name) DO UPDATE SET"
                                         " config_json = excluded.config_json, updated_at = ") +
                                 kNow);
    upsert.bind(1, name);
    upsert.bind(2, config_json);
    upsert.exec();
    const std::int64_t id = *find_campaign(name);
    transaction.commit();
    return id;
  });
}

std::optional<std::int64_t> Store::find_campaign(const std::string& name) const {
  return impl_->guarded([&]() -> std::optional<std::int64_t> {
    SQLite::Statement s(impl_->db, "SELECT id FROM campaigns WHERE name = ?");
    s.bind(1, name);
    if (!s.executeStep()) return std::nullopt;
    return s.getColumn(0).getInt64();
  });
}

std::optional<DoneRun> Store::done_run_at(std::int64_t campaign_id, const RunCoordinates& at) const {
  return impl_->guarded([&]() -> std::optional<DoneRun> {
    SQLite::Statement s(impl_->db,
                        "SELECT r.hash, res.outcome FROM campaign_runs cr JOIN runs r ON r.id = cr.run_id"
                        " JOIN results res ON res.run_id = r.id WHERE cr.campaign_id = ? AND r.status = 'done'"
                        " AND r.mu_s = ? AND r.stress_ratio = ? AND r.pressure = ? AND r.n = ? AND r.seed = ?");
    s.bind(1, campaign_id);
    internal::bind_coordinates(s, 2, at);
    if (!s.executeStep()) return std::nullopt;
    return DoneRun{s.getColumn(0).getString(), s.getColumn(1).getString()};
  });
}

std::vector<std::string> Store::campaign_names() const {
  return impl_->guarded([&] {
    SQLite::Statement s(impl_->db, "SELECT name FROM campaigns ORDER BY name");
    std::vector<std::string> names;
    while (s.executeStep()) names.push_back(s.getColumn(0).getString());
    return names;
  });
}

std::string Store::campaign_config(std::int64_t campaign_id) const {
  return impl_->guarded([&] {
    SQLite::Statement s(impl_->db, "SELECT config_json FROM campaigns WHERE id = ?");
    s.bind(1, campaign_id);
    if (!s.executeStep()) {
      throw store_error(impl_->path, "no campaign with id " + std::to_string(campaign_id));
    }
    return s.getColumn(0).getString();
  });
}

std::pair<std::int64_t, bool> Store::add_run(std::int64_t campaign_id, const std::string& hash,
                                             const std::string& spec_json,
                                             const RunCoordinates& at) {
  return add_runs(campaign_id, {{hash, spec_json, at, {}}}).front();
}

std::vector<std::pair<std::int64_t, bool>> Store::add_runs(std::int64_t campaign_id,
                                                           const std::vector<PlannedRun>& runs) {
  return add_refined_runs(campaign_id, runs, {});
}

std::vector<std::pair<std::int64_t, bool>> Store::add_refined_runs(std::int64_t campaign_id,
                                                                   const std::vector<PlannedRun>& runs,
                                                                   const std::vector<RefinementPoint>& points) {
  return impl_->guarded([&] {
    SQLite::Transaction transaction(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
    internal::RunInserter inserter(impl_->db, campaign_id);
    std::vector<std::pair<std::int64_t, bool>> added;
    added.reserve(runs.size());
    for (const PlannedRun& run : runs) added.push_back(inserter.add(run));
    SQLite::Statement insert(impl_->db,
                             "INSERT INTO refinement_points (campaign_id, mu_s, pressure, n, stress_ratio, first_seed,"
                             " seeds, ordinal, design, reason) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"
                             " ON CONFLICT DO NOTHING");
    for (const RefinementPoint& point : points) {
      insert.bind(1, campaign_id);
      insert.bind(2, point.at.mu_s);
      insert.bind(3, point.at.pressure);
      insert.bind(4, point.at.n);
      insert.bind(5, point.at.stress_ratio);
      insert.bind(6, point.at.seed);
      insert.bind(7, point.seeds);
      insert.bind(8, point.ordinal);
      insert.bind(9, point.design);
      insert.bind(10, point.reason);
      insert.exec();
      insert.reset();
    }
    transaction.commit();
    return added;
  });
}

std::vector<RefinementPoint> Store::refinement_points(std::int64_t campaign_id) const {
  return impl_->guarded([&] {
    SQLite::Statement s(impl_->db,
                        "SELECT mu_s, pressure, n, stress_ratio, first_seed, seeds, ordinal, design, reason FROM refinement_points"
                        " WHERE campaign_id = ? ORDER BY mu_s, pressure, n, stress_ratio, first_seed");
    s.bind(1, campaign_id);
    std::vector<RefinementPoint> points;
    while (s.executeStep()) {
      RefinementPoint p;
      p.at.mu_s = s.getColumn(0).getDouble();
      p.at.pressure = s.getColumn(1).getDouble();
      p.at.n = s.getColumn(2).getInt64();
      p.at.stress_ratio = s.getColumn(3).getDouble();
      p.at.seed = s.getColumn(4).getInt64();
      p.seeds = s.getColumn(5).getInt();
      p.ordinal = s.getColumn(6).getInt();
      p.design = s.getColumn(7).getString();
      p.reason = s.getColumn(8).getString();
      points.push_back(std::move(p));
    }
    return points;
  });
}

std::optional<RunRecord> Store::run_by_hash(const std::string& hash) const {
  return impl_->guarded([&]() -> std::optional<RunRecord> {
    // A shared run is reported under the first campaign that planned it.
    SQLite::Statement s(impl_->db,
                        select_runs_sql("(SELECT min(campaign_id) FROM campaign_runs"
                                        " WHERE run_id = r.id)",
                                        "FROM runs r WHERE r.hash = ?"));
    s.bind(1, hash);
    if (!s.executeStep()) return std::nullopt;
    return read_run(s, impl_->path);
  });
}

std::vector<RunRecord> Store::runs(std::int64_t campaign_id,
                                   std::optional<RunStatus> status) const {
  if (status) return impl_->runs_with_status(campaign_id, *status, 0, kNoLimit);
  return impl_->guarded([&] {
    SQLite::Statement s(impl_->db,
                        select_runs_sql("cr.campaign_id",
                                        "FROM campaign_runs cr JOIN runs r ON r.id = cr.run_id"
                                        " WHERE cr.campaign_id = ? ORDER BY r.id"));
    s.bind(1, campaign_id);
    std::vector<RunRecord> records;
    while (s.executeStep()) records.push_back(read_run(s, impl_->path));
    return records;
  });
}

std::vector<RunRecord> Store::next_runs(std::int64_t campaign_id, RunStatus status, std::int64_t after_run_id,
                                        std::size_t limit) const {
  return impl_->runs_with_status(campaign_id, status, after_run_id, static_cast<std::int64_t>(limit));
}

void Store::mark_running(std::int64_t run_id, const std::string& host, std::int64_t pid) {
  impl_->guarded([&] {
    SQLite::Statement s(impl_->db, std::string("UPDATE runs SET status = 'running',"
                                               " attempts = attempts + 1, started_at = ") +
                                       kNow +
                                       ", worker_host = ?, worker_pid = ?"
                                       " WHERE id = ? AND status <> 'done'");
    s.bind(1, host);
    s.bind(2, pid);
    s.bind(3, run_id);
    impl_->require_changed(s.exec(), run_id, "start");
  });
}

void Store::mark_done(std::int64_t run_id, const ResultRecord& result,
                      const std::vector<TimeseriesPoint>& series) {
  if (result.measured.size() != kMeasuredNames.size()) {
    throw store_error(impl_->path, "result of run " + std::to_string(run_id) + " has " +
                                       std::to_string(result.measured.size()) +
                                       " measured values, expected " +
                                       std::to_string(kMeasuredNames.size()));
  }
  impl_->guarded([&] {
    SQLite::Transaction transaction(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement s(impl_->db, std::string("UPDATE runs SET status = 'done',"
                                               " finished_at = ") +
                                       kNow + " WHERE id = ?");
    s.bind(1, run_id);
    impl_->require_changed(s.exec(), run_id, "finish");
    // Storing a result again replaces it, so ingesting the same result twice is harmless.
    for (const char* table : {"results", "timeseries"}) {
      SQLite::Statement clear(impl_->db,
                              std::string("DELETE FROM ") + table + " WHERE run_id = ?");
      clear.bind(1, run_id);
      clear.exec();
    }
    internal::insert_result(impl_->db, run_id, result);
    internal::insert_series(impl_->db, run_id, series);
    transaction.commit();
  });
}

void Store::mark_failed(std::int64_t run_id, const std::string& error) {
  impl_->guarded([&] {
    SQLite::Statement s(impl_->db, std::string("UPDATE runs SET status = 'failed', error = ?,"
                                               " finished_at = ") +
                                       kNow + " WHERE id = ? AND status <> 'done'");
    s.bind(1, error);
    s.bind(2, run_id);
    impl_->require_changed(s.exec(), run_id, "fail");
  });
}

void Store::requeue(std::int64_t run_id, const std::string& reason, Attempt attempt) {
  impl_->guarded([&] {
    SQLite::Statement s(impl_->db, attempt == Attempt::kRefunded
                                       ? "UPDATE runs SET status = 'queued', error = ?, attempts = max(attempts - 1, 0)"
                                         " WHERE id = ? AND status <> 'done'"
                                       : "UPDATE runs SET status = 'queued', error = ?"
                                         " WHERE id = ? AND status <> 'done'");
    s.bind(1, reason);
    s.bind(2, run_id);
    impl_->require_changed(s.exec(), run_id, "requeue");
  });
}

int Store::requeue_interrupted(std::int64_t campaign_id) {
  return impl_->guarded([&] {
    SQLite::Statement s(impl_->db, "UPDATE runs SET status = 'queued', error = ?"
                                   " WHERE status = 'running' AND id IN"
                                   " (SELECT run_id FROM campaign_runs WHERE campaign_id = ?)");
    s.bind(1, kInterrupted);
    s.bind(2, campaign_id);
    return s.exec();
  });
}

StatusCounts Store::counts(std::int64_t campaign_id) const {
  return impl_->guarded([&] {
    SQLite::Statement s(impl_->db, "SELECT status, runs FROM campaign_status_counts WHERE campaign_id = ?");
    s.bind(1, campaign_id);
    StatusCounts counts;
    while (s.executeStep()) {
      const std::int64_t count = s.getColumn(1).getInt64();
      switch (parse_status(s.getColumn(0).getString(), impl_->path)) {
        case RunStatus::kQueued: counts.queued = count; break;
        case RunStatus::kRunning: counts.running = count; break;
        case RunStatus::kDone: counts.done = count; break;
        case RunStatus::kFailed: counts.failed = count; break;
        case RunStatus::kLost: counts.lost = count; break;
      }
    }
    return counts;
  });
}

std::optional<ResultRecord> Store::result(std::int64_t run_id) const {
  return impl_->guarded([&] { return internal::select_result(impl_->db, run_id); });
}

std::vector<StatePoint> Store::state_points(std::int64_t campaign_id) const {
  return impl_->guarded([&] { return internal::select_state_points(impl_->db, campaign_id); });
}

std::vector<StatePoint> Store::state_points(std::int64_t campaign_id, const Boundary& boundary) const {
  return impl_->guarded([&] { return internal::select_state_points(impl_->db, campaign_id, boundary); });
}

std::vector<BoundaryRunRecord> Store::done_runs(std::int64_t campaign_id) const {
  return impl_->guarded([&] { return internal::select_done_runs(impl_->db, campaign_id); });
}

void Store::replace_critical_values(std::int64_t campaign_id,
                                    const std::vector<CriticalValueRecord>& values) {
  impl_->guarded([&] {
    SQLite::Transaction transaction(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
    internal::replace_critical_value_rows(impl_->db, campaign_id, values);
    transaction.commit();
  });
}

std::vector<CriticalValueRecord> Store::critical_values(std::int64_t campaign_id) const {
  return impl_->guarded([&] { return internal::select_critical_value_rows(impl_->db, campaign_id); });
}

Store::Table Store::query(const std::string& sql,
                          const std::vector<std::string>& parameters) const {
  if (impl_->mode != Mode::kReadOnly) {
    throw store_error(impl_->path, "query needs a read-only store");
  }
  return internal::run_text_query(impl_->db.getHandle(), impl_->path, sql, parameters);
}

bool Store::integrity_ok() const {
  return impl_->guarded([&] {
    SQLite::Statement s(impl_->db, "PRAGMA integrity_check");
    return s.executeStep() && s.getColumn(0).getString() == "ok";
  });
}

}  // namespace flowarrest::db
