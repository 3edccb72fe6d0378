#include "db/internal/run_rows.h"

#include "db/internal/store_error.h"

namespace flowarrest::db::internal {

RunStatus parse_status(const std::string& text, const std::string& path) {
  for (RunStatus s : {RunStatus::kQueued, RunStatus::kRunning, RunStatus::kDone,
                      RunStatus::kFailed, RunStatus::kLost}) {
    if (to_string(s) == text) return s;
  }
  throw store_error(path, "unknown run status '" + text + "'");
}

std::string select_runs_sql(std::string_view campaign_id, std::string_view rest) {
  return "SELECT " + std::string(campaign_id) +
         ", r.id, r.hash, r.spec_json, r.mu_s, r.stress_ratio, r.pressure, r.n, r.seed,"
         " r.status, r.attempts, coalesce(r.error, ''), coalesce(r.worker_host, ''),"
         " coalesce(r.worker_pid, 0) " +
         std::string(rest);
}

RunRecord read_run(const SQLite::Statement& s, const std::string& path) {
  RunRecord run;
  run.campaign_id = s.getColumn(0).getInt64();
  run.id = s.getColumn(1).getInt64();
  run.hash = s.getColumn(2).getString();
  run.spec_json = s.getColumn(3).getString();
  run.at = {s.getColumn(4).getDouble(), s.getColumn(5).getDouble(), s.getColumn(6).getDouble(),
            s.getColumn(7).getInt64(), s.getColumn(8).getInt64()};
  run.status = parse_status(s.getColumn(9).getString(), path);
  run.attempts = s.getColumn(10).getInt();
  run.error = s.getColumn(11).getString();
  run.worker_host = s.getColumn(12).getString();
  run.worker_pid = s.getColumn(13).getInt64();
  return run;
}

void bind_coordinates(SQLite::Statement& s, int first, const RunCoordinates& at) {
  s.bind(first, at.mu_s);
  s.bind(first + 1, at.stress_ratio);
  s.bind(first + 2, at.pressure);
  s.bind(first + 3, at.n);
  s.bind(first + 4, at.seed);
}

RunInserter::RunInserter(SQLite::Database& db, std::int64_t campaign_id)
    : db_(db),
      campaign_id_(campaign_id),
      insert_(db, "INSERT INTO runs (hash, spec_json, mu_s, stress_ratio, pressure, n, seed, parent_run_id)"
                  " VALUES (?, ?, ?, ?, ?, ?, ?, (SELECT id FROM runs WHERE hash = ?))"
                  " ON CONFLICT (hash) DO NOTHING"),
      find_(db, "SELECT id FROM runs WHERE hash = ?"),
      link_(db, "INSERT OR IGNORE INTO campaign_runs (campaign_id, run_id) VALUES (?, ?)") {}

std::pair<std::int64_t, bool> RunInserter::add(const PlannedRun& run) {
  insert_.reset();
  insert_.bind(1, run.hash);
  insert_.bind(2, run.spec_json);
  bind_coordinates(insert_, 3, run.at);
  if (run.parent_hash.empty()) {
    insert_.bind(8);  // NULL: no parent
  } else {
    insert_.bind(8, run.parent_hash);
  }
  const bool is_new = insert_.exec() == 1;
  const std::int64_t run_id = is_new ? db_.getLastInsertRowid() : id_of(run.hash);
  link_.reset();
  link_.bind(1, campaign_id_);
  link_.bind(2, run_id);
  link_.exec();
  return {run_id, is_new};
}

std::int64_t RunInserter::id_of(const std::string& hash) {
  find_.reset();
  find_.bind(1, hash);
  find_.executeStep();
  return find_.getColumn(0).getInt64();
}

}  // namespace flowarrest::db::internal
