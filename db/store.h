#pragma once
// The campaign results store: one SQLite database (WAL, foreign keys, busy timeout) with a
// versioned schema. Only the campaign manager process writes it; workers never do.
// Knows nothing of the engine: runs are identified by a hash and described by their JSON spec
// and a few indexed coordinates.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "db/records.h"

namespace flowarrest::db {

// A database that cannot be used: not a flowarrest database, a newer schema, unreadable or
// unwritable. The message names the file.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Store {
 public:
  enum class Mode { kReadWrite, kReadOnly };
  // Creates the file and the schema when missing (read-write only), migrates older schemas,
  // refuses a newer schema or a file that is not a flowarrest database.
  static Store open(const std::string& path, Mode mode = Mode::kReadWrite);
  ~Store();
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;

  static int schema_version();  // of this build

  // Campaigns, by unique name. create_or_get keeps an existing campaign's id and replaces its
  // config JSON.
  std::int64_t create_or_get_campaign(const std::string& name, const std::string& config_json);
  std::optional<std::int64_t> find_campaign(const std::string& name) const;
  std::vector<std::string> campaign_names() const;
  std::string campaign_config(std::int64_t campaign_id) const;

  // Adds a run unless its hash is already present (in any campaign); returns the run's id and
  // whether it was new. A run of another campaign with the same hash is shared, not copied:
  // the link table campaign_runs records membership.
  std::pair<std::int64_t, bool> add_run(std::int64_t campaign_id, const std::string& hash,
                                        const std::string& spec_json, const RunCoordinates& at);
  // Each run as add_run adds it, in order, all in one transaction: every run is added or, when
  // one fails, none. A hash given twice is one run, new the first time only. Returns each run's
  // id and whether it was new.
  std::vector<std::pair<std::int64_t, bool>> add_runs(std::int64_t campaign_id, const std::vector<PlannedRun>& runs);
  // add_runs for the runs of state points refinement chose, with the design that chose each
  // point's seeds recorded in the same transaction (seeds recorded before keep their record).
  std::vector<std::pair<std::int64_t, bool>> add_refined_runs(std::int64_t campaign_id,
                                                              const std::vector<PlannedRun>& runs,
                                                              const std::vector<RefinementPoint>& points);
  // The seeds refinement added to the campaign, by boundary, stress ratio and first seed.
  std::vector<RefinementPoint> refinement_points(std::int64_t campaign_id) const;
  std::optional<RunRecord> run_by_hash(const std::string& hash) const;
  std::vector<RunRecord> runs(std::int64_t campaign_id, std::optional<RunStatus> status = {}) const;
  // A page of the campaign's runs with this status: at most `limit`, with ids above
  // after_run_id, in id order. Reads those runs only, however many the campaign holds.
  std::vector<RunRecord> next_runs(std::int64_t campaign_id, RunStatus status, std::int64_t after_run_id,
                                   std::size_t limit) const;

  // State transitions, each one short transaction.
  void mark_running(std::int64_t run_id, const std::string& host, std::int64_t pid);  // attempts += 1
  void mark_done(std::int64_t run_id, const ResultRecord& result,
                 const std::vector<TimeseriesPoint>& series);
  void mark_failed(std::int64_t run_id, const std::string& error);
  // Back to queued. A run that was stopped on request or by a time limit, with a checkpoint
  // to continue from, gets its attempt back: only failures count towards max_attempts.
  enum class Attempt { kCounts, kRefunded };
  void requeue(std::int64_t run_id, const std::string& reason, Attempt attempt = Attempt::kCounts);
  // The error a run left running by a manager that stopped gets when it is requeued.
  static constexpr const char* kRequeuedAfterManagerStopped = "interrupted: requeued after the manager stopped";
  // Runs left "running" by a manager that died: back to queued (status lost is not kept;
  // the reason goes to error). Returns how many.
  int requeue_interrupted(std::int64_t campaign_id);

  // Kept up to date by the database itself (schema version 3), so reading them costs the same
  // at any campaign size.
  StatusCounts counts(std::int64_t campaign_id) const;
  std::optional<ResultRecord> result(std::int64_t run_id) const;
  std::vector<StatePoint> state_points(std::int64_t campaign_id) const;
  // One boundary's state points, in stress-ratio order: the same points as state_points() has
  // for it, reading that boundary's runs only.
  std::vector<StatePoint> state_points(std::int64_t campaign_id, const Boundary& boundary) const;

  // Every run of the campaign that is done with an outcome other than failed (arrest, flow,
  // undecided), ordered by (mu_s, pressure, n, stress_ratio, seed): what the estimators fit.
  // Reads index entries only, no run's or result's row.
  std::vector<BoundaryRunRecord> done_runs(std::int64_t campaign_id) const;
  // The campaign's done run at these coordinates (hash and outcome), or nothing: where a run of
  // a protocol path finds its parent.
  std::optional<DoneRun> done_run_at(std::int64_t campaign_id, const RunCoordinates& at) const;

  // Replaced as a whole for the campaign, every method's together.
  void replace_critical_values(std::int64_t campaign_id, const std::vector<CriticalValueRecord>& values);
  std::vector<CriticalValueRecord> critical_values(std::int64_t campaign_id) const;

  // A read-only query with bound parameters (the store must be open read-only, so any write
  // fails in SQLite itself). Returns column names and rows of text (NULL as "").
  struct Table {
    std::vector<std::string> columns;
    std::vector<std::vector<std::string>> rows;
  };
  Table query(const std::string& sql, const std::vector<std::string>& parameters = {}) const;

  bool integrity_ok() const;  // PRAGMA integrity_check

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace flowarrest::db
