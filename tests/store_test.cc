// The SQLite results store: schema creation and refusal of foreign or newer files, run
// deduplication, status transitions, results and state points, critical values, and the
// read-only query path.
#include "db/store.h"

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <optional>
#include <stdexcept>
#include <tuple>

#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest::db {
namespace {

namespace fs = std::filesystem;
using testing::read_text;

std::string scratch_file(const std::string& test, const std::string& name = "results.sqlite") {
  return (flowarrest::testing::scratch_dir("store_" + test) / name).string();
}

// The error is one line, starts with the database file, and says `expected`.
void expect_store_error(const std::function<void()>& action, const std::string& path,
                        const std::string& expected) {
  try {
    action();
    ADD_FAILURE() << "no StoreError; expected one saying: " << expected;
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

RunCoordinates at(double mu_s, double stress_ratio, std::int64_t seed = 1) {
  return {mu_s, stress_ratio, 1e-4, 1000, seed};
}

// A result whose measured means and errors are all different, for round trips.
ResultRecord distinct_result(const std::string& outcome, double offset = 0) {
  ResultRecord r;
  r.outcome = outcome;
  if (outcome == "arrest") r.t_arrest_tc = 1234.5 + offset;
  for (std::size_t i = 0; i < kMeasuredNames.size(); ++i) {
    r.measured.push_back({offset + 0.1 * static_cast<double>(i) + 1.0 / 3.0,
                          1e-3 * static_cast<double>(i + 1)});
  }
  r.strain = 0.75;
  r.steps = 123456;
  r.wall_seconds = 12.25;
  r.summary_json = R"({"outcome": ")" + outcome + R"("})";
  return r;
}

// Every measured mean is `mean` with error `error`.
ResultRecord uniform_result(const std::string& outcome, double mean, double error,
                            std::optional<double> t_arrest = {}) {
  ResultRecord r = distinct_result(outcome);
  r.t_arrest_tc = t_arrest;
  for (Measured& m : r.measured) m = {mean, error};
  return r;
}

void finish(Store& store, std::int64_t run_id, const ResultRecord& result) {
  store.mark_running(run_id, "host", 42);
  store.mark_done(run_id, result, {});
}

std::string query_one(const std::string& path, const std::string& sql,
                      const std::vector<std::string>& parameters = {}) {
  const Store reader = Store::open(path, Store::Mode::kReadOnly);
  const Store::Table table = reader.query(sql, parameters);
  if (table.rows.size() != 1 || table.rows[0].size() != 1) {
    ADD_FAILURE() << "expected one value from: " << sql;
    return "";
  }
  return table.rows[0][0];
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// What migration 7 added, taken away again: a file as version 6 left it.
// What migration 8 added, taken away again: a file as version 7 left it.
void back_to_version_7(SQLite::Database& raw) {
  raw.exec("ALTER TABLE timeseries DROP COLUMN strain; ALTER TABLE timeseries DROP COLUMN sxy;"
           " ALTER TABLE timeseries DROP COLUMN Axy; ALTER TABLE timeseries DROP COLUMN ac;"
           " DELETE FROM schema_migrations WHERE version = 8; PRAGMA user_version = 7");
}

void back_to_version_6(SQLite::Database& raw) {
  back_to_version_7(raw);
  raw.exec("DROP INDEX runs_by_parent; ALTER TABLE runs DROP COLUMN parent_run_id;"
           " DELETE FROM schema_migrations WHERE version = 7");
}

// What migration 6 added, taken away again: a file as version 5 left it.
void back_to_version_5(SQLite::Database& raw) {
  back_to_version_6(raw);
  raw.exec("DROP TABLE refinement_points; DELETE FROM schema_migrations WHERE version = 6");
}

// What migration 5 changed, taken back: a file as version 4 left it, but for the critical view,
// which becomes one version 4 never had (migration 5 replaces it).
void back_to_version_4(SQLite::Database& raw) {
  back_to_version_5(raw);
  raw.exec(R"sql(
    DROP VIEW critical;
    CREATE TABLE critical_values_v4 (
      id INTEGER PRIMARY KEY, campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
      mu_s REAL NOT NULL, pressure REAL NOT NULL, n INTEGER NOT NULL, name TEXT NOT NULL, value REAL,
      error REAL NOT NULL DEFAULT 0, bound TEXT NOT NULL DEFAULT '', note TEXT NOT NULL DEFAULT '',
      computed_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
      UNIQUE (campaign_id, mu_s, pressure, n, name));
    INSERT INTO critical_values_v4 SELECT id, campaign_id, mu_s, pressure, n, name, value, error, bound, note,
      computed_at FROM critical_values;
    DROP TABLE critical_values;
    ALTER TABLE critical_values_v4 RENAME TO critical_values;
    CREATE VIEW critical AS SELECT 'version 4' AS shown;
    DROP TRIGGER result_added;
    DROP TRIGGER result_changed;
    DROP TABLE result_durations;
    DROP INDEX runs_by_boundary;
    CREATE INDEX runs_by_boundary ON runs (mu_s, pressure, n, stress_ratio, id, status);
    DELETE FROM schema_migrations WHERE version = 5;
  )sql");
}

// What migrations 3 to 5 added, taken away again: a file as version 2 left it.
void back_to_version_2(SQLite::Database& raw) {
  back_to_version_4(raw);
  for (const char* trigger : {"campaign_run_added", "campaign_run_removed", "run_leaves_its_campaigns",
                              "run_status_changed"}) {
    raw.exec(std::string("DROP TRIGGER ") + trigger);
  }
  raw.exec("DROP TABLE campaign_status_counts");
  raw.exec("DROP INDEX runs_by_boundary");
  raw.exec("DROP INDEX runs_by_state_point");
  raw.exec("CREATE INDEX runs_by_state_point ON runs (mu_s, stress_ratio, pressure, n)");
  raw.exec("DROP VIEW state_points");  // it reads the index below
  raw.exec("DROP INDEX results_for_state_points");
  raw.exec("CREATE VIEW state_points AS SELECT 'version 2' AS outcome");
  raw.exec("DELETE FROM schema_migrations WHERE version >= 3");
}

// The counts as counted from the runs themselves.
StatusCounts recounted(const std::string& path, std::int64_t campaign_id) {
  const Store reader = Store::open(path, Store::Mode::kReadOnly);
  const auto table = reader.query(
      "SELECT r.status, count(*) FROM campaign_runs cr JOIN runs r ON r.id = cr.run_id"
      " WHERE cr.campaign_id = ? GROUP BY r.status",
      {std::to_string(campaign_id)});
  StatusCounts c;
  for (const auto& row : table.rows) {
    const std::int64_t n = std::stoll(row[1]);
    if (row[0] == "queued") c.queued = n;
    if (row[0] == "running") c.running = n;
    if (row[0] == "done") c.done = n;
    if (row[0] == "failed") c.failed = n;
    if (row[0] == "lost") c.lost = n;
  }
  return c;
}

void expect_counts(const StatusCounts& actual, const StatusCounts& expected, const std::string& when) {
  EXPECT_EQ(actual.queued, expected.queued) << when;
  EXPECT_EQ(actual.running, expected.running) << when;
  EXPECT_EQ(actual.done, expected.done) << when;
  EXPECT_EQ(actual.failed, expected.failed) << when;
  EXPECT_EQ(actual.lost, expected.lost) << when;
}

TEST(Store, CreatesTheSchemaAndReopensWithoutChangingIt) {
  const std::string path = scratch_file("create");
  {
    Store store = Store::open(path);
    store.create_or_get_campaign("sweep", R"({"a": 1})");
    EXPECT_TRUE(store.integrity_ok());
  }
  {
    Store store = Store::open(path);
    EXPECT_EQ(store.campaign_names(), std::vector<std::string>{"sweep"});
  }
  EXPECT_EQ(Store::schema_version(), 8);
  EXPECT_EQ(query_one(path, "SELECT group_concat(version) FROM schema_migrations"), "1,2,3,4,5,6,7,8");
  EXPECT_EQ(query_one(path, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM sqlite_master WHERE type = 'view'"), "2");
}

TEST(Store, ResultsTableHasAColumnPairPerMeasuredName) {
  const std::string path = scratch_file("columns");
  Store::open(path);
  const Store reader = Store::open(path, Store::Mode::kReadOnly);
  const auto columns = reader.query("SELECT name FROM pragma_table_info('results')");
  std::vector<std::string> names;
  for (const auto& row : columns.rows) names.push_back(row[0]);
  for (const std::string& name : kMeasuredNames) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
    EXPECT_NE(std::find(names.begin(), names.end(), name + "_err"), names.end()) << name;
  }
}

TEST(Store, MigratesAVersion1DatabaseToStatePointsWithoutFailedRuns) {
  const std::string path = scratch_file("version1");
  {
    Store store = Store::open(path);
    const auto campaign = store.create_or_get_campaign("sweep", "{}");
    finish(store, store.add_run(campaign, "a", "{}", at(0.3, 0.6, 1)).first, uniform_result("failed", 1e-6, 0.0));
    finish(store, store.add_run(campaign, "b", "{}", at(0.3, 0.6, 2)).first, uniform_result("failed", 1e-6, 0.0));
  }
  {  // Back to version 1 as far as the log and the view go: a view version 1 never had.
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    back_to_version_2(raw);
    raw.exec("DELETE FROM schema_migrations WHERE version = 2");
    raw.exec("DROP VIEW state_points");
    raw.exec("CREATE VIEW state_points AS SELECT 'version 1' AS outcome");
  }
  expect_store_error([&] { Store::open(path, Store::Mode::kReadOnly); }, path,
                     "schema version 1 is older than this build's 8; open it once for writing to migrate it");
  Store::open(path);
  EXPECT_EQ(query_one(path, "SELECT group_concat(version) FROM schema_migrations"), "1,2,3,4,5,6,7,8");
  EXPECT_EQ(query_one(path, "SELECT outcome || ' ' || failed || ' ' || ifnull(phi, 'none') FROM state_points"),
            "failed 2 none");
}

// A version 6 file gains the runs' parent column, empty: none of its runs had a parent.
TEST(Store, MigratesAVersion6DatabaseToRunsWithParents) {
  const std::string path = scratch_file("version6");
  {
    Store store = Store::open(path);
    const auto campaign = store.create_or_get_campaign("sweep", "{}");
    finish(store, store.add_run(campaign, "a", "{}", at(0.3, 0.1, 1)).first, distinct_result("arrest"));
  }
  {
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    back_to_version_6(raw);
  }
  expect_store_error([&] { Store::open(path, Store::Mode::kReadOnly); }, path,
                     "schema version 6 is older than this build's 8; open it once for writing to migrate it");
  const Store store = Store::open(path);
  EXPECT_EQ(query_one(path, "SELECT group_concat(version) FROM schema_migrations"), "1,2,3,4,5,6,7,8");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM runs WHERE parent_run_id IS NULL"), "1");
  EXPECT_EQ(store.done_run_at(*store.find_campaign("sweep"), at(0.3, 0.1, 1))->outcome, "arrest");
  EXPECT_FALSE(store.done_run_at(*store.find_campaign("sweep"), at(0.3, 0.1, 2)).has_value());
}

// A version 7 file's time series gain the strain, shear and fabric columns, NULL in its rows:
// its runs never measured them there.
TEST(Store, MigratesAVersion7DatabaseToTimeSeriesWithStrainAndFabric) {
  const std::string path = scratch_file("version7");
  {
    Store store = Store::open(path);
    const auto campaign = store.create_or_get_campaign("sweep", "{}");
    finish(store, store.add_run(campaign, "a", "{}", at(0.3, 0.1, 1)).first, distinct_result("arrest"));
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    raw.exec("INSERT INTO timeseries (run_id, time_tc, phi, mu, p, gdot, I, Z) VALUES (1, 0, 0.6, 0.1, 1e-4, 0, 0, 4)");
  }
  {
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    back_to_version_7(raw);
  }
  expect_store_error([&] { Store::open(path, Store::Mode::kReadOnly); }, path,
                     "schema version 7 is older than this build's 8; open it once for writing to migrate it");
  Store::open(path);
  EXPECT_EQ(query_one(path, "SELECT group_concat(version) FROM schema_migrations"), "1,2,3,4,5,6,7,8");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM timeseries WHERE strain IS NULL AND sxy IS NULL AND Axy IS NULL"
                            " AND ac IS NULL"),
            query_one(path, "SELECT count(*) FROM timeseries"));
}

TEST(Store, RefusesANewerSchemaVersion) {
  const std::string path = scratch_file("newer");
  Store::open(path);
  {
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    raw.exec("INSERT INTO schema_migrations (version, description) VALUES (9, 'from the future')");
  }
  const std::string expected = "schema version 9 is newer than this build's 8";
  expect_store_error([&] { Store::open(path); }, path, expected);
  expect_store_error([&] { Store::open(path, Store::Mode::kReadOnly); }, path, expected);
}

TEST(Store, RefusesAnSqliteFileThatIsNotFlowarrestAndLeavesItAlone) {
  const std::string path = scratch_file("foreign");
  {
    SQLite::Database raw(path, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    raw.exec("CREATE TABLE notes (text TEXT); INSERT INTO notes VALUES ('mine')");
  }
  const std::string before = read_text(path);
  expect_store_error([&] { Store::open(path); }, path, "not a flowarrest database");
  expect_store_error([&] { Store::open(path, Store::Mode::kReadOnly); }, path,
                     "not a flowarrest database");
  EXPECT_TRUE(read_text(path) == before) << "the foreign database was modified";
}

TEST(Store, RefusesAGarbageFileAndLeavesItAlone) {
  const std::string dir = flowarrest::testing::scratch_dir("store_garbage").string();
  std::string long_garbage;
  for (int i = 0; i < 100; ++i) long_garbage += "phi,mu,p\n0.58,0.3,1e-4\n";
  for (const std::string& bytes : {std::string("not a database\n"), long_garbage}) {
    const std::string path = dir + "/garbage.sqlite";
    write_file(path, bytes);
    expect_store_error([&] { Store::open(path); }, path, "not a flowarrest database");
    expect_store_error([&] { Store::open(path, Store::Mode::kReadOnly); }, path,
                       "not a flowarrest database");
    EXPECT_TRUE(read_text(path) == bytes) << "the garbage file was modified";
  }
}

TEST(Store, ReadOnlyOpenCreatesNothing) {
  const std::string missing = scratch_file("read_only_missing");
  expect_store_error([&] { Store::open(missing, Store::Mode::kReadOnly); }, missing,
                     "no such database");
  EXPECT_FALSE(fs::exists(missing));

  const std::string empty = scratch_file("read_only_empty");
  write_file(empty, "");
  expect_store_error([&] { Store::open(empty, Store::Mode::kReadOnly); }, empty,
                     "not a flowarrest database");
  EXPECT_EQ(fs::file_size(empty), 0u);
}

TEST(Store, AnEmptyFileBecomesADatabase) {
  const std::string path = scratch_file("empty");
  write_file(path, "");
  Store store = Store::open(path);
  EXPECT_TRUE(store.campaign_names().empty());
  EXPECT_TRUE(store.integrity_ok());
}

TEST(Store, CampaignsAreFoundByNameAndKeepTheirIdWhenTheConfigChanges) {
  Store store = Store::open(scratch_file("campaigns"));
  const auto id = store.create_or_get_campaign("sweep", R"({"v": 1})");
  EXPECT_EQ(store.create_or_get_campaign("sweep", R"({"v": 2})"), id);
  EXPECT_EQ(store.campaign_config(id), R"({"v": 2})");
  EXPECT_EQ(store.find_campaign("sweep"), id);
  EXPECT_EQ(store.find_campaign("other"), std::nullopt);
  expect_store_error([&] { store.campaign_config(id + 100); }, scratch_file("campaigns"),
                     "no campaign with id");
}

TEST(Store, AddRunDeduplicatesByHashAcrossCampaigns) {
  Store store = Store::open(scratch_file("dedup"));
  const auto first = store.create_or_get_campaign("first", "{}");
  const auto second = store.create_or_get_campaign("second", "{}");
  const auto [id, is_new] = store.add_run(first, "hash-a", R"({"seed": 1})", at(0.3, 0.5));
  EXPECT_TRUE(is_new);
  const auto again = store.add_run(first, "hash-a", R"({"seed": 1})", at(0.3, 0.5));
  EXPECT_EQ(again, std::pair(id, false));
  const auto shared = store.add_run(second, "hash-a", R"({"seed": 1})", at(0.3, 0.5));
  EXPECT_EQ(shared, std::pair(id, false));
  store.add_run(second, "hash-b", R"({"seed": 2})", at(0.3, 0.5, 2));

  ASSERT_EQ(store.runs(first).size(), 1u);
  ASSERT_EQ(store.runs(second).size(), 2u);
  EXPECT_EQ(store.runs(second)[0].id, id);
  EXPECT_EQ(store.runs(second)[0].campaign_id, second);

  const auto record = store.run_by_hash("hash-a");
  ASSERT_TRUE(record);
  EXPECT_EQ(record->id, id);
  EXPECT_EQ(record->spec_json, R"({"seed": 1})");
  EXPECT_EQ(record->at.mu_s, 0.3);
  EXPECT_EQ(record->at.stress_ratio, 0.5);
  EXPECT_EQ(record->at.pressure, 1e-4);
  EXPECT_EQ(record->at.n, 1000);
  EXPECT_EQ(record->status, RunStatus::kQueued);
  EXPECT_EQ(store.run_by_hash("hash-z"), std::nullopt);

  // Marking the shared run done marks it done in both campaigns.
  finish(store, id, distinct_result("flow"));
  EXPECT_EQ(store.counts(first).done, 1);
  EXPECT_EQ(store.counts(second).done, 1);
  EXPECT_EQ(store.counts(second).queued, 1);
}

TEST(Store, AddRunToAMissingCampaignFails) {
  const std::string path = scratch_file("missing_campaign");
  Store store = Store::open(path);
  expect_store_error([&] { store.add_run(99, "hash", "{}", at(0, 0)); }, path,
                     "FOREIGN KEY constraint failed");
  EXPECT_EQ(store.run_by_hash("hash"), std::nullopt);
}

TEST(Store, AddRunsDeduplicatesAsAddRunDoes) {
  Store store = Store::open(scratch_file("add_runs"));
  const auto first = store.create_or_get_campaign("first", "{}");
  const auto second = store.create_or_get_campaign("second", "{}");
  const auto existing = store.add_run(first, "hash-a", R"({"seed": 1})", at(0.3, 0.5, 1)).first;
  const auto added = store.add_runs(second, {{"hash-b", R"({"seed": 2})", at(0.3, 0.5, 2)},
                                             {"hash-a", R"({"seed": 1})", at(0.3, 0.5, 1)},
                                             {"hash-c", R"({"seed": 3})", at(0.3, 0.6, 3)},
                                             {"hash-b", R"({"seed": 2})", at(0.3, 0.5, 2)}});
  ASSERT_EQ(added.size(), 4u);
  EXPECT_TRUE(added[0].second);
  EXPECT_EQ(added[1], std::pair(existing, false)) << "another campaign's run is shared";
  EXPECT_TRUE(added[2].second);
  EXPECT_EQ(added[3], std::pair(added[0].first, false)) << "a hash given twice is one run";
  EXPECT_LT(added[0].first, added[2].first) << "new runs get their ids in the order given";

  ASSERT_EQ(store.runs(second).size(), 3u);
  EXPECT_EQ(store.runs(first).size(), 1u);
  const RunRecord c = *store.run_by_hash("hash-c");
  EXPECT_EQ(c.id, added[2].first);
  EXPECT_EQ(c.spec_json, R"({"seed": 3})");
  EXPECT_EQ(c.at.stress_ratio, 0.6);
  EXPECT_EQ(c.at.seed, 3);
  EXPECT_EQ(c.status, RunStatus::kQueued);
  EXPECT_EQ(store.counts(second).queued, 3);
  EXPECT_EQ(store.counts(first).queued, 1);

  EXPECT_TRUE(store.add_runs(second, {}).empty());
  const auto again = store.add_runs(second, {{"hash-c", R"({"seed": 99})", at(0.3, 0.6, 3)}});
  EXPECT_EQ(again, (std::vector{std::pair(c.id, false)}));
  EXPECT_EQ(store.run_by_hash("hash-c")->spec_json, R"({"seed": 3})") << "a run found by its hash is left as it was";
  EXPECT_EQ(store.counts(second).queued, 3);
}

// One transaction: a batch is added whole or not at all.
TEST(Store, AddRunsThatFailsMidwayAddsNothing) {
  const std::string path = scratch_file("add_runs_fail");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  store.add_run(campaign, "before", "{}", at(0.3, 0.1, 1));
  RunCoordinates unstorable = at(0.3, 0.2, 3);
  unstorable.mu_s = std::numeric_limits<double>::quiet_NaN();  // stored as NULL, which mu_s refuses
  expect_store_error(
      [&] {
        store.add_runs(campaign, {{"first", "{}", at(0.3, 0.2, 1)},
                                  {"second", "{}", at(0.3, 0.2, 2)},
                                  {"third", "{}", unstorable},
                                  {"fourth", "{}", at(0.3, 0.2, 4)}});
      },
      path, "NOT NULL constraint failed: runs.mu_s");
  EXPECT_EQ(store.run_by_hash("first"), std::nullopt);
  EXPECT_EQ(store.run_by_hash("second"), std::nullopt);
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM runs"), "1");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM campaign_runs"), "1");
  expect_counts(store.counts(campaign), {1, 0, 0, 0, 0}, "after the failed batch");
  EXPECT_EQ(store.add_runs(campaign, {{"first", "{}", at(0.3, 0.2, 1)}}).front().second, true)
      << "nothing of the failed batch is left to find";
}

TEST(Store, StatusTransitionsAndCounts) {
  const std::string path = scratch_file("transitions");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  const auto a = store.add_run(campaign, "a", "{}", at(0.3, 0.5, 1)).first;
  const auto b = store.add_run(campaign, "b", "{}", at(0.3, 0.5, 2)).first;
  store.add_run(campaign, "c", "{}", at(0.3, 0.5, 3));

  store.mark_running(a, "node7", 4242);
  RunRecord run = *store.run_by_hash("a");
  EXPECT_EQ(run.status, RunStatus::kRunning);
  EXPECT_EQ(run.attempts, 1);
  EXPECT_EQ(run.worker_host, "node7");
  EXPECT_EQ(run.worker_pid, 4242);

  store.mark_failed(a, "worker killed by signal 9");
  run = *store.run_by_hash("a");
  EXPECT_EQ(run.status, RunStatus::kFailed);
  EXPECT_EQ(run.error, "worker killed by signal 9");

  store.requeue(a, "retry 2 of 3");
  run = *store.run_by_hash("a");
  EXPECT_EQ(run.status, RunStatus::kQueued);
  EXPECT_EQ(run.attempts, 1);
  EXPECT_EQ(run.error, "retry 2 of 3");

  store.mark_running(a, "node8", 99);
  EXPECT_EQ(store.run_by_hash("a")->attempts, 2);
  store.requeue(a, "cut by its time limit", Store::Attempt::kRefunded);
  EXPECT_EQ(store.run_by_hash("a")->attempts, 1) << "a run stopped with a checkpoint gets its attempt back";
  store.mark_running(a, "node8", 99);
  EXPECT_EQ(store.run_by_hash("a")->attempts, 2);
  store.mark_done(a, distinct_result("arrest"), {});
  EXPECT_EQ(store.run_by_hash("a")->status, RunStatus::kDone);
  EXPECT_EQ(store.run_by_hash("a")->error, "cut by its time limit") << "the reason of the earlier attempt is kept";
  store.mark_running(b, "node8", 100);

  const StatusCounts counts = store.counts(campaign);
  EXPECT_EQ(counts.queued, 1);
  EXPECT_EQ(counts.running, 1);
  EXPECT_EQ(counts.done, 1);
  EXPECT_EQ(counts.failed, 0);
  EXPECT_EQ(counts.lost, 0);
  EXPECT_EQ(store.runs(campaign, RunStatus::kRunning).size(), 1u);
  EXPECT_EQ(store.runs(campaign, RunStatus::kRunning)[0].id, b);
  EXPECT_EQ(store.runs(campaign, RunStatus::kFailed).size(), 0u);

  // A done run is never run again, and a missing one is named.
  expect_store_error([&] { store.mark_running(a, "node9", 1); }, path, "it is done");
  expect_store_error([&] { store.mark_failed(a, "late"); }, path, "it is done");
  expect_store_error([&] { store.requeue(a, "again"); }, path, "it is done");
  expect_store_error([&] { store.mark_running(12345, "node9", 1); }, path, "no run with id 12345");
  expect_store_error([&] { store.mark_done(12345, distinct_result("flow"), {}); }, path,
                     "no run with id 12345");
  EXPECT_EQ(store.run_by_hash("a")->attempts, 2);
  EXPECT_TRUE(store.integrity_ok());
}

TEST(Store, CountsFollowEveryChangeOfStatusAndMembership) {
  const std::string path = scratch_file("counts");
  Store store = Store::open(path);
  const auto mine = store.create_or_get_campaign("mine", "{}");
  const auto other = store.create_or_get_campaign("other", "{}");
  const auto a = store.add_run(mine, "a", "{}", at(0.3, 0.1, 1)).first;
  const auto b = store.add_run(mine, "b", "{}", at(0.3, 0.1, 2)).first;
  const auto c = store.add_run(mine, "c", "{}", at(0.3, 0.1, 3)).first;
  store.add_run(other, "a", "{}", at(0.3, 0.1, 1));  // shared
  store.add_run(other, "d", "{}", at(0.3, 0.1, 4));
  const auto check = [&](const std::string& when) {
    for (const auto id : {mine, other}) expect_counts(store.counts(id), recounted(path, id), when);
  };
  check("planned");
  store.mark_running(a, "host", 1);
  store.mark_running(b, "host", 2);
  check("running");
  store.mark_done(a, distinct_result("flow"), {});
  check("done");
  store.mark_failed(b, "crashed");
  check("failed");
  store.requeue(b, "retry");
  store.requeue(c, "a queued run requeued stays queued");
  check("requeued");
  store.mark_running(c, "host", 3);
  store.requeue_interrupted(mine);
  check("interrupted");
  expect_counts(store.counts(mine), {2, 0, 1, 0, 0}, "mine");
  expect_counts(store.counts(other), {1, 0, 1, 0, 0}, "other");

  {  // Whoever deletes a run or a campaign, the counts follow.
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    raw.exec("PRAGMA foreign_keys = ON");
    raw.exec("DELETE FROM runs WHERE hash = 'a'");
  }
  check("a shared run deleted");
  expect_counts(store.counts(other), {1, 0, 0, 0, 0}, "other without the shared run");
  {
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    raw.exec("PRAGMA foreign_keys = ON");
    raw.exec("DELETE FROM campaigns WHERE name = 'mine'");
  }
  expect_counts(store.counts(mine), {}, "a deleted campaign");
  expect_counts(store.counts(other), {1, 0, 0, 0, 0}, "the other campaign");
  expect_counts(store.counts(12345), {}, "no such campaign");
}

TEST(Store, MigratesAVersion2DatabaseToCountsKeptByTheDatabase) {
  const std::string path = scratch_file("version2");
  {
    Store store = Store::open(path);
    const auto mine = store.create_or_get_campaign("mine", "{}");
    const auto other = store.create_or_get_campaign("other", "{}");
    finish(store, store.add_run(mine, "a", "{}", at(0.3, 0.1, 1)).first, distinct_result("arrest"));
    store.mark_running(store.add_run(mine, "b", "{}", at(0.3, 0.1, 2)).first, "host", 1);
    store.add_run(mine, "c", "{}", at(0.3, 0.1, 3));
    store.add_run(other, "a", "{}", at(0.3, 0.1, 1));
  }
  {
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    back_to_version_2(raw);
  }
  Store store = Store::open(path);
  EXPECT_EQ(query_one(path, "SELECT group_concat(version) FROM schema_migrations"), "1,2,3,4,5,6,7,8");
  const auto mine = *store.find_campaign("mine"), other = *store.find_campaign("other");
  expect_counts(store.counts(mine), {1, 1, 1, 0, 0}, "mine, migrated");
  expect_counts(store.counts(other), {0, 0, 1, 0, 0}, "other, migrated");
  store.mark_running(store.run_by_hash("c")->id, "host", 2);
  expect_counts(store.counts(mine), {0, 2, 1, 0, 0}, "mine, after a run started");
  EXPECT_EQ(query_one(path, "SELECT outcome || ' ' || runs || ' ' || arrested FROM state_points WHERE campaign = 'other'"),
            "arrest 1 1");
  EXPECT_TRUE(store.integrity_ok());
}

TEST(Store, MigratesAVersion3DatabaseToTheFasterStatePointsView) {
  const std::string path = scratch_file("version3");
  {
    Store store = Store::open(path);
    const auto campaign = store.create_or_get_campaign("sweep", "{}");
    finish(store, store.add_run(campaign, "a", "{}", at(0.3, 0.1, 1)).first, uniform_result("arrest", 1.0, 0.1, 10.0));
    finish(store, store.add_run(campaign, "b", "{}", at(0.3, 0.1, 2)).first, uniform_result("arrest", 3.0, 0.1, 30.0));
    finish(store, store.add_run(campaign, "c", "{}", at(0.3, 0.5, 1)).first, uniform_result("failed", 1e-6, 0.0));
    store.add_run(campaign, "d", "{}", at(0.3, 0.5, 2));
  }
  {  // Version 3 as far as the log goes, with a view version 3 never had.
    SQLite::Database raw(path, SQLite::OPEN_READWRITE);
    back_to_version_4(raw);
    raw.exec("DELETE FROM schema_migrations WHERE version = 4");
    raw.exec("DROP VIEW state_points");
    raw.exec("CREATE VIEW state_points AS SELECT 'version 3' AS outcome");
  }
  Store::open(path);
  EXPECT_EQ(query_one(path, "SELECT group_concat(version) FROM schema_migrations"), "1,2,3,4,5,6,7,8");
  EXPECT_EQ(query_one(path, "SELECT group_concat(outcome || ' ' || runs || ' ' || done || ' ' || ifnull(phi, 'none') || ' '"
                            " || ifnull(mean_t_arrest_tc, 'none'), '; ') FROM state_points"),
            "arrest 2 2 2.0 20.0; pending 2 1 none none");
}

TEST(Store, NextRunsPagesOneStatusOfOneCampaignInIdOrder) {
  Store store = Store::open(scratch_file("next_runs"));
  const auto mine = store.create_or_get_campaign("mine", "{}");
  const auto other = store.create_or_get_campaign("other", "{}");
  const auto q1 = store.add_run(mine, "q1", "{}", at(0.3, 0.1, 1)).first;
  const auto elsewhere = store.add_run(other, "o1", "{}", at(0.3, 0.1, 2)).first;
  const auto q2 = store.add_run(mine, "q2", "{}", at(0.3, 0.1, 3)).first;
  const auto running = store.add_run(mine, "r1", "{}", at(0.3, 0.1, 4)).first;
  store.mark_running(running, "host", 1);
  const auto q3 = store.add_run(mine, "q3", "{}", at(0.3, 0.1, 5)).first;
  const auto shared = store.add_run(other, "s", "{}", at(0.3, 0.1, 6)).first;
  store.add_run(mine, "s", "{}", at(0.3, 0.1, 6));
  const auto ids = [](const std::vector<RunRecord>& runs) {
    std::vector<std::int64_t> out;
    for (const RunRecord& r : runs) out.push_back(r.id);
    return out;
  };
  using Ids = std::vector<std::int64_t>;
  EXPECT_EQ(ids(store.next_runs(mine, RunStatus::kQueued, 0, 2)), (Ids{q1, q2}));
  EXPECT_EQ(ids(store.next_runs(mine, RunStatus::kQueued, q2, 10)), (Ids{q3, shared}));
  EXPECT_EQ(ids(store.next_runs(mine, RunStatus::kQueued, shared, 10)), Ids{});
  EXPECT_EQ(ids(store.next_runs(mine, RunStatus::kRunning, 0, 10)), Ids{running});
  EXPECT_EQ(ids(store.next_runs(other, RunStatus::kQueued, 0, 10)), (Ids{elsewhere, shared}));
  EXPECT_EQ(ids(store.runs(mine, RunStatus::kQueued)), (Ids{q1, q2, q3, shared}));
  const RunRecord page = store.next_runs(mine, RunStatus::kQueued, q3, 1).at(0);
  EXPECT_EQ(page.campaign_id, mine) << "a shared run is listed under the campaign asked for";
  EXPECT_EQ(page.hash, "s");
  EXPECT_EQ(page.at.seed, 6);
}

TEST(Store, RequeueInterruptedMovesOnlyThatCampaignsRunningRuns) {
  Store store = Store::open(scratch_file("requeue"));
  const auto mine = store.create_or_get_campaign("mine", "{}");
  const auto other = store.create_or_get_campaign("other", "{}");
  const auto running = store.add_run(mine, "r1", "{}", at(0, 0.1, 1)).first;
  const auto also_running = store.add_run(mine, "r2", "{}", at(0, 0.1, 2)).first;
  const auto done = store.add_run(mine, "r3", "{}", at(0, 0.1, 3)).first;
  const auto elsewhere = store.add_run(other, "r4", "{}", at(0, 0.1, 4)).first;
  for (auto id : {running, also_running, elsewhere}) store.mark_running(id, "host", 1);
  finish(store, done, distinct_result("flow"));

  EXPECT_EQ(store.requeue_interrupted(mine), 2);
  const RunRecord requeued = *store.run_by_hash("r1");
  EXPECT_EQ(requeued.status, RunStatus::kQueued);
  EXPECT_EQ(requeued.attempts, 1);
  EXPECT_EQ(requeued.error, "interrupted: requeued after the manager stopped");
  EXPECT_EQ(store.run_by_hash("r3")->status, RunStatus::kDone);
  EXPECT_EQ(store.run_by_hash("r4")->status, RunStatus::kRunning);
  EXPECT_EQ(store.requeue_interrupted(mine), 0);
}

TEST(Store, ResultRoundTripsEveryMeasuredValue) {
  const std::string path = scratch_file("result");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  const auto id = store.add_run(campaign, "a", "{}", at(0.3, 0.5)).first;
  EXPECT_EQ(store.result(id), std::nullopt);

  ResultRecord written = distinct_result("arrest");
  written.measured[7].error = std::numeric_limits<double>::quiet_NaN();  // stored as NULL
  const std::vector<TimeseriesPoint> series = {{0.5, 0.55, 0.4, 1e-4, 1e-3, 1e-2, 4.5, 0.25, -4e-5, -0.125, 0.2},
                                               {1.0, 0.56, 0.35, 1.1e-4, 1e-4, 1e-3, 4.9, -0.5, 3e-5, 0.0625, 0.15}};
  store.mark_running(id, "host", 1);
  store.mark_done(id, written, series);

  const auto read = store.result(id);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->outcome, "arrest");
  EXPECT_EQ(read->t_arrest_tc, written.t_arrest_tc);
  ASSERT_EQ(read->measured.size(), kMeasuredNames.size());
  for (std::size_t i = 0; i < kMeasuredNames.size(); ++i) {
    EXPECT_EQ(read->measured[i].mean, written.measured[i].mean) << kMeasuredNames[i];
    if (i == 7) {
      EXPECT_TRUE(std::isnan(read->measured[i].error));
    } else {
      EXPECT_EQ(read->measured[i].error, written.measured[i].error) << kMeasuredNames[i];
    }
  }
  EXPECT_EQ(read->strain, written.strain);
  EXPECT_EQ(read->steps, written.steps);
  EXPECT_EQ(read->wall_seconds, written.wall_seconds);
  EXPECT_EQ(read->summary_json, written.summary_json);

  EXPECT_EQ(query_one(path, "SELECT count(*) FROM timeseries WHERE run_id = ?",
                      {std::to_string(id)}),
            "2");
  EXPECT_EQ(query_one(path, "SELECT I FROM timeseries WHERE run_id = ? AND time_tc = 1",
                      {std::to_string(id)}),
            "0.001");
  EXPECT_EQ(query_one(path, "SELECT Z FROM timeseries WHERE time_tc = 0.5"), "4.5");
  EXPECT_EQ(query_one(path, "SELECT strain || ' ' || sxy || ' ' || Axy || ' ' || ac FROM timeseries WHERE time_tc = 1"),
            "-0.5 3.0e-05 0.0625 0.15");
}

TEST(Store, ResultWithTheWrongNumberOfMeasuredValuesIsRefused) {
  const std::string path = scratch_file("short_result");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  const auto id = store.add_run(campaign, "a", "{}", at(0.3, 0.5)).first;
  ResultRecord result = distinct_result("flow");
  result.measured.pop_back();
  expect_store_error([&] { store.mark_done(id, result, {}); }, path, "expected 20");
  EXPECT_EQ(store.run_by_hash("a")->status, RunStatus::kQueued);
}

TEST(Store, AnUnknownOutcomeIsRefusedAndTheRunStaysUnfinished) {
  const std::string path = scratch_file("bad_outcome");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  const auto id = store.add_run(campaign, "a", "{}", at(0.3, 0.5)).first;
  store.mark_running(id, "host", 1);
  expect_store_error([&] { store.mark_done(id, distinct_result("exploded"), {}); }, path,
                     "CHECK constraint failed");
  EXPECT_EQ(store.run_by_hash("a")->status, RunStatus::kRunning);
  EXPECT_EQ(store.result(id), std::nullopt);
}

const StatePoint& point_at(const std::vector<StatePoint>& points, double stress_ratio) {
  for (const StatePoint& p : points) {
    if (p.at.stress_ratio == stress_ratio) return p;
  }
  throw std::runtime_error("no state point at stress ratio " + std::to_string(stress_ratio));
}

TEST(Store, StatePointsAggregateTheirSeeds) {
  const std::string path = scratch_file("state_points");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  int seed = 0;
  auto run = [&](double stress_ratio) {
    ++seed;
    return store.add_run(campaign, "run" + std::to_string(seed), "{}", at(0.3, stress_ratio, seed))
        .first;
  };
  // 0.1: two arrested seeds with means 1 and 3 (errors 0.3 and 0.4).
  finish(store, run(0.1), uniform_result("arrest", 1.0, 0.3, 100.0));
  finish(store, run(0.1), uniform_result("arrest", 3.0, 0.4, 300.0));
  // 0.2: arrest and flow.  0.3: arrest and undecided.  0.4: one flowing run, one queued.
  finish(store, run(0.2), uniform_result("arrest", 1.0, 0.1, 50.0));
  finish(store, run(0.2), uniform_result("flow", 2.0, 0.1));
  finish(store, run(0.3), uniform_result("arrest", 1.0, 0.1, 70.0));
  finish(store, run(0.3), uniform_result("undecided", 1.0, 0.1));
  finish(store, run(0.4), uniform_result("flow", 5.0, 0.25));
  run(0.4);
  // 0.5: two flowing seeds.
  finish(store, run(0.5), uniform_result("flow", 2.0, 0.0));
  finish(store, run(0.5), uniform_result("flow", 2.0, 0.0));
  // 0.6: both seeds failed (blown apart).  0.7: one flowing seed, one failed.
  finish(store, run(0.6), uniform_result("failed", 1e-6, 0.0));
  finish(store, run(0.6), uniform_result("failed", 1e-6, 0.0));
  finish(store, run(0.7), uniform_result("flow", 4.0, 0.5));
  finish(store, run(0.7), uniform_result("failed", 1e-6, 0.0));

  const std::vector<StatePoint> points = store.state_points(campaign);
  ASSERT_EQ(points.size(), 7u);

  const StatePoint& arrest = point_at(points, 0.1);
  EXPECT_EQ(arrest.outcome, "arrest");
  EXPECT_EQ(arrest.runs, 2);
  EXPECT_EQ(arrest.done, 2);
  EXPECT_EQ(arrest.arrested, 2);
  EXPECT_EQ(arrest.at.mu_s, 0.3);
  EXPECT_EQ(arrest.at.pressure, 1e-4);
  EXPECT_EQ(arrest.at.n, 1000);
  ASSERT_EQ(arrest.measured.size(), kMeasuredNames.size());
  // scatter^2 = 2 over k = 2 runs, mean(err^2) = 0.125: sqrt(2/2 + 0.125/2).
  EXPECT_DOUBLE_EQ(arrest.measured[0].mean, 2.0);
  EXPECT_DOUBLE_EQ(arrest.measured[0].error, std::sqrt(1.0625));
  EXPECT_DOUBLE_EQ(arrest.measured.back().error, std::sqrt(1.0625));
  EXPECT_DOUBLE_EQ(*arrest.mean_t_arrest_tc, 200.0);

  const StatePoint& mixed = point_at(points, 0.2);
  EXPECT_EQ(mixed.outcome, "mixed");
  EXPECT_EQ(mixed.arrested, 1);
  EXPECT_EQ(mixed.flowing, 1);
  EXPECT_DOUBLE_EQ(*mixed.mean_t_arrest_tc, 50.0);

  const StatePoint& undecided = point_at(points, 0.3);
  EXPECT_EQ(undecided.outcome, "mixed");
  EXPECT_EQ(undecided.undecided, 1);

  const StatePoint& pending = point_at(points, 0.4);
  EXPECT_EQ(pending.outcome, "pending");
  EXPECT_EQ(pending.runs, 2);
  EXPECT_EQ(pending.done, 1);
  // One done run: its own mean and error, no scatter term.
  EXPECT_DOUBLE_EQ(pending.measured[3].mean, 5.0);
  EXPECT_DOUBLE_EQ(pending.measured[3].error, 0.25);
  EXPECT_EQ(pending.mean_t_arrest_tc, std::nullopt);

  const StatePoint& flow = point_at(points, 0.5);
  EXPECT_EQ(flow.outcome, "flow");
  EXPECT_EQ(flow.flowing, 2);
  EXPECT_DOUBLE_EQ(flow.measured[0].error, 0.0);

  // A failed run describes no state: it enters no mean, and a failed seed keeps its point from
  // being flow.
  const StatePoint& failed = point_at(points, 0.6);
  EXPECT_EQ(failed.outcome, "failed");
  EXPECT_EQ(failed.failed, 2);
  EXPECT_TRUE(std::isnan(failed.measured[0].mean));
  const StatePoint& flow_and_failed = point_at(points, 0.7);
  EXPECT_EQ(flow_and_failed.outcome, "mixed");
  EXPECT_EQ(flow_and_failed.flowing, 1);
  EXPECT_EQ(flow_and_failed.failed, 1);
  EXPECT_DOUBLE_EQ(flow_and_failed.measured[0].mean, 4.0);
  EXPECT_DOUBLE_EQ(flow_and_failed.measured[0].error, 0.5);

  // The state_points view agrees.
  const Store reader = Store::open(path, Store::Mode::kReadOnly);
  const auto view = reader.query(
      "SELECT stress_ratio, outcome, runs, done, arrested, flowing, undecided, phi,"
      " mean_t_arrest_tc FROM state_points WHERE campaign = ? ORDER BY stress_ratio",
      {"sweep"});
  const std::vector<std::vector<std::string>> expected = {
      {"0.1", "arrest", "2", "2", "2", "0", "0", "2", "200"},
      {"0.2", "mixed", "2", "2", "1", "1", "0", "1.5", "50"},
      {"0.3", "mixed", "2", "2", "1", "0", "1", "1", "70"},
      {"0.4", "pending", "2", "1", "0", "1", "0", "5", ""},
      {"0.5", "flow", "2", "2", "0", "2", "0", "2", ""},
      {"0.6", "failed", "2", "2", "0", "0", "0", "", ""},
      {"0.7", "mixed", "2", "2", "0", "1", "0", "4", ""}};
  EXPECT_EQ(view.rows, expected);
}

void expect_same_point(const StatePoint& a, const StatePoint& b) {
  const std::string where = "at tau_a/p_a = " + std::to_string(b.at.stress_ratio);
  EXPECT_EQ(a.at.mu_s, b.at.mu_s) << where;
  EXPECT_EQ(a.at.stress_ratio, b.at.stress_ratio) << where;
  EXPECT_EQ(a.at.pressure, b.at.pressure) << where;
  EXPECT_EQ(a.at.n, b.at.n) << where;
  EXPECT_EQ(std::tie(a.runs, a.done, a.arrested, a.flowing, a.undecided, a.failed),
            std::tie(b.runs, b.done, b.arrested, b.flowing, b.undecided, b.failed))
      << where;
  EXPECT_EQ(a.outcome, b.outcome) << where;
  EXPECT_EQ(a.mean_t_arrest_tc, b.mean_t_arrest_tc) << where;
  ASSERT_EQ(a.measured.size(), b.measured.size()) << where;
  for (std::size_t i = 0; i < a.measured.size(); ++i) {
    if (std::isnan(a.measured[i].mean) && std::isnan(b.measured[i].mean)) continue;  // not measured in either
    EXPECT_EQ(a.measured[i].mean, b.measured[i].mean) << where << ", " << kMeasuredNames[i];
    EXPECT_EQ(a.measured[i].error, b.measured[i].error) << where << ", " << kMeasuredNames[i];
  }
}

TEST(Store, ABoundarysStatePointsAreTheCampaignsPointsThere) {
  Store store = Store::open(scratch_file("boundary_points"));
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  const auto other = store.create_or_get_campaign("other", "{}");
  const std::vector<Boundary> boundaries = {{0.3, 1e-4, 1000}, {0.3, 1e-4, 2000}, {0.3, 2e-4, 1000}, {0.5, 1e-4, 1000}};
  int run = 0;
  // Stress ratios out of order, so that ids do not follow them; some runs done, some not.
  for (double ratio : {0.4, 0.1, 0.3, 0.2}) {
    for (const Boundary& b : boundaries) {
      for (std::int64_t seed = 1; seed <= 2; ++seed) {
        ++run;
        const auto id = store.add_run(campaign, "run" + std::to_string(run), "{}",
                                      {b.mu_s, ratio, b.pressure, b.n, seed}).first;
        if (run % 5 == 0) continue;
        const std::string outcome = ratio < 0.25 ? "arrest" : (run % 3 == 0 ? "failed" : "flow");
        finish(store, id, distinct_result(outcome, 0.01 * run));
      }
    }
  }
  // Another campaign's seed at one of the points is not this campaign's.
  store.add_run(other, "elsewhere", "{}", {0.3, 0.1, 1e-4, 1000, 3});

  const std::vector<StatePoint> all = store.state_points(campaign);
  for (const Boundary& b : boundaries) {
    std::vector<StatePoint> expected;
    std::copy_if(all.begin(), all.end(), std::back_inserter(expected), [&](const StatePoint& p) {
      return p.at.mu_s == b.mu_s && p.at.pressure == b.pressure && p.at.n == b.n;
    });
    const std::vector<StatePoint> points = store.state_points(campaign, b);
    ASSERT_EQ(points.size(), 4u);
    ASSERT_EQ(points.size(), expected.size());
    for (std::size_t i = 0; i < points.size(); ++i) expect_same_point(points[i], expected[i]);
    EXPECT_TRUE(std::is_sorted(points.begin(), points.end(), [](const StatePoint& x, const StatePoint& y) {
      return x.at.stress_ratio < y.at.stress_ratio;
    }));
  }
  EXPECT_TRUE(store.state_points(campaign, {0.7, 1e-4, 1000}).empty());
  EXPECT_EQ(store.state_points(other, boundaries[0]).size(), 1u);
}

TEST(Store, CriticalValuesAreReplacedAsAWhole) {
  const std::string path = scratch_file("critical");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  CriticalValueRecord mu_c{0.3, 1e-4, 1000, "mu_c", 0.41, 0.02, "", "bracket 0.4..0.42"};
  CriticalValueRecord phi_c{0.3, 1e-4, 1000, "phi_c", std::nullopt, 0, "> 0.45", "no flow side"};
  store.replace_critical_values(campaign, {mu_c, phi_c});

  const auto read = store.critical_values(campaign);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].name, "mu_c");
  EXPECT_EQ(read[0].value, 0.41);
  EXPECT_EQ(read[0].error, 0.02);
  EXPECT_EQ(read[0].note, "bracket 0.4..0.42");
  EXPECT_EQ(read[1].name, "phi_c");
  EXPECT_EQ(read[1].value, std::nullopt);
  EXPECT_EQ(read[1].bound, "> 0.45");
  EXPECT_EQ(read[1].mu_s, 0.3);
  EXPECT_EQ(read[1].pressure, 1e-4);
  EXPECT_EQ(read[1].n, 1000);

  EXPECT_EQ(query_one(path, "SELECT shown FROM critical WHERE campaign = ? AND name = 'phi_c'",
                      {"sweep"}),
            "unbracketed > 0.45");
  EXPECT_EQ(query_one(path, "SELECT shown FROM critical WHERE name = 'mu_c'"), "0.41 +- 0.02");

  mu_c.value = 0.415;
  store.replace_critical_values(campaign, {mu_c});
  const auto replaced = store.critical_values(campaign);
  ASSERT_EQ(replaced.size(), 1u);
  EXPECT_EQ(replaced[0].value, 0.415);
}

class StoreQuery : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = scratch_file("query");
    Store store = Store::open(path_);
    const auto campaign = store.create_or_get_campaign("sweep", "{}");
    store.add_run(campaign, "a", "{}", at(0.3, 0.1, 1));
    store.add_run(campaign, "b", "{}", at(0.3, 0.2, 2));
    const auto done = store.add_run(campaign, "c", "{}", at(0.3, 0.3, 3)).first;
    finish(store, done, distinct_result("flow"));
  }
  std::string run_count() const { return query_one(path_, "SELECT count(*) FROM runs"); }
  std::string path_;
};

TEST_F(StoreQuery, BindsParameters) {
  const Store reader = Store::open(path_, Store::Mode::kReadOnly);
  EXPECT_EQ(reader.query("SELECT count(*) FROM runs WHERE status = ?", {"queued"}).rows[0][0], "2");
  EXPECT_EQ(reader.query("SELECT count(*) FROM runs WHERE status = ?", {"queued' OR '1'='1"})
                .rows[0][0],
            "0");
  // Text parameters meet numeric columns through SQLite's affinity.
  EXPECT_EQ(reader.query("SELECT hash FROM runs WHERE stress_ratio = ?", {"0.2"}).rows,
            std::vector<std::vector<std::string>>{{"b"}});
  const auto table = reader.query("SELECT hash, mu_s, n, error FROM runs WHERE hash = ?1", {"a"});
  EXPECT_EQ(table.columns, (std::vector<std::string>{"hash", "mu_s", "n", "error"}));
  EXPECT_EQ(table.rows, (std::vector<std::vector<std::string>>{{"a", "0.3", "1000", ""}}));
  // Shortest text that reads back as the same double.
  EXPECT_EQ(reader.query("SELECT 0.1 + 0.2").rows[0][0], "0.30000000000000004");
  EXPECT_EQ(std::stod(reader.query("SELECT 1.0 / 3").rows[0][0]), 1.0 / 3);
  expect_store_error([&] { reader.query("SELECT ?", {}); }, path_, "1 parameter(s) but 0");
  expect_store_error([&] { reader.query("SELECT nonsense FROM runs"); }, path_, "no such column");
}

TEST_F(StoreQuery, RefusesWritesAndLeavesTheDatabaseUnchanged) {
  const Store reader = Store::open(path_, Store::Mode::kReadOnly);
  for (const char* sql : {"INSERT INTO campaigns (name, config_json) VALUES ('x', '{}')",
                          "UPDATE runs SET status = 'lost'", "DELETE FROM runs",
                          "DROP TABLE results", "CREATE INDEX more ON runs (seed)",
                          "SELECT 1; DELETE FROM runs", "PRAGMA user_version = 5"}) {
    EXPECT_THROW(reader.query(sql), StoreError) << sql;
  }
  EXPECT_EQ(run_count(), "3");
  EXPECT_EQ(query_one(path_, "SELECT count(*) FROM runs WHERE status = 'lost'"), "0");
  EXPECT_EQ(query_one(path_, "SELECT count(*) FROM results"), "1");
  EXPECT_EQ(query_one(path_, "PRAGMA journal_mode"), "wal");
  EXPECT_TRUE(reader.integrity_ok());
}

TEST_F(StoreQuery, NeedsAReadOnlyStore) {
  const Store writer = Store::open(path_);
  expect_store_error([&] { writer.query("SELECT 1"); }, path_, "query needs a read-only store");
}

TEST_F(StoreQuery, AReadOnlyStoreCannotWriteThroughItsOwnMethods) {
  Store reader = Store::open(path_, Store::Mode::kReadOnly);
  const auto id = reader.run_by_hash("a")->id;
  expect_store_error([&] { reader.mark_failed(id, "x"); }, path_, "readonly");
  expect_store_error([&] { reader.create_or_get_campaign("new", "{}"); }, path_, "readonly");
  EXPECT_EQ(reader.run_by_hash("a")->status, RunStatus::kQueued);
  EXPECT_EQ(reader.campaign_names(), std::vector<std::string>{"sweep"});
}

TEST_F(StoreQuery, AReaderSeesTheWritersCommits) {
  Store writer = Store::open(path_);
  const Store reader = Store::open(path_, Store::Mode::kReadOnly);
  writer.add_run(*writer.find_campaign("sweep"), "d", "{}", at(0.3, 0.4, 4));
  EXPECT_EQ(reader.query("SELECT count(*) FROM runs").rows[0][0], "4");
}

// Root ignores file permissions, so these cases cannot be staged when running as root.
TEST(Store, OpeningAWriteProtectedDatabaseForWritingFails) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: chmod does not stop root writing";
  const fs::path dir = flowarrest::testing::scratch_dir("store_write_protected");
  const std::string path = (dir / "results.sqlite").string();
  Store::open(path);

  fs::permissions(path, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  expect_store_error([&] { Store::open(path); }, path, "cannot open for writing: Permission denied");
  EXPECT_FALSE(fs::exists(path + "-shm"));
  EXPECT_FALSE(fs::exists(path + "-wal"));

  // A reader of the write-protected file leaves -wal and -shm files as write-protected as the
  // file was; a writer names them.
  Store::open(path, Store::Mode::kReadOnly);
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write);
  bool named_one = false;
  for (const std::string suffix : {"-wal", "-shm"}) {
    if (!fs::exists(path + suffix)) continue;
    if (!named_one) {
      expect_store_error([&] { Store::open(path); }, path,
                         "results.sqlite" + suffix + ": Permission denied");
      named_one = true;
    }
    fs::permissions(path + suffix, fs::perms::owner_read | fs::perms::owner_write);
  }

  const std::string fresh = (dir / "fresh.sqlite").string();
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  expect_store_error([&] { Store::open(path); }, path, "cannot open for writing in its directory");
  expect_store_error([&] { Store::open(fresh); }, fresh, "cannot open for writing in its directory");
  fs::permissions(dir, fs::perms::owner_all);
  EXPECT_FALSE(fs::exists(fresh));
  EXPECT_TRUE(Store::open(path).integrity_ok());
}

}  // namespace
}  // namespace flowarrest::db
