// The text dump of a campaign database and its restore (db/dump.h): a round trip keeps every
// row bit for bit and dumps to the same bytes; the dump is SQL that SQLite itself reads as the
// same rows; and every dump that cannot be restored is refused with one line naming the file
// and line, leaving nothing behind.
#include "db/dump.h"

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "db/internal/schema.h"
#include "db/store.h"
#include "tests/test_support.h"

namespace flowarrest::db {
namespace {

namespace fs = std::filesystem;
constexpr double kInf = std::numeric_limits<double>::infinity();

class Dump : public ::testing::Test {
 protected:
  Dump() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = flowarrest::testing::scratch_dir(std::string("dump_") + info->name());
  }
  ~Dump() override { fs::remove_all(dir_); }

  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  static std::string dump_of(const std::string& db_path, DumpOptions options = {}) {
    std::ostringstream out;
    dump_database(db_path, out, options);
    return out.str();
  }

  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }

  fs::path dir_;
};

ResultRecord result(const std::string& outcome, double offset, const std::string& summary) {
  ResultRecord r;
  r.outcome = outcome;
  if (outcome == "arrest") r.t_arrest_tc = 1234.5 + offset;
  for (std::size_t i = 0; i < kMeasuredNames.size(); ++i) {
    r.measured.push_back({offset + 0.1 * static_cast<double>(i) + 1.0 / 3.0, 1e-3 * static_cast<double>(i + 1)});
  }
  r.measured[3] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};  // not measured
  r.strain = 0.75 + offset;
  r.steps = 123456;
  r.wall_seconds = 12.25;
  r.summary_json = summary;
  return r;
}

std::vector<TimeseriesPoint> series(double offset) {
  return {{0.0, 0.1 + offset, 0.3, 1e-4, 1e-3, 1e-2, 4.0, 0, 0, 0, 0},
          {1.0 / 3.0, 0.58, 0.31, 1.0000000000000002e-4, 0, 0, 5.5, 0.125, -1e-5, -0.25, 0.25}};
}

CriticalValueRecord with_intervals() {
  CriticalValueRecord v{0.3, 1e-4, 1000, "mu_c", 0.389, 0.008, "", "probit over 60 runs"};
  v.method = "outcome_model";
  v.low68 = 0.381;
  v.high68 = kInf;
  v.low95 = -kInf;
  v.high95 = 0.1 + 0.2;
  v.settings = R"({"penalty":"firth","note":"it's"})";
  return v;
}

// Two campaigns sharing a run, runs in every status, results of every outcome with summaries
// holding newlines, quotes and UTF-8, time series, and critical values with intervals.
void fill(const std::string& path) {
  Store store = Store::open(path);
  const auto quick = store.create_or_get_campaign("quick", "{\n  \"name\": \"quick\",\n  \"note\": \"it's\\r\"\n}");
  const auto other = store.create_or_get_campaign("other's", "{}");
  const RunCoordinates at{0.3, 0.2, 1e-4, 1000, 1};
  const auto id = [&](const std::string& hash, double ratio, std::int64_t seed) {
    return store.add_run(quick, hash, R"({"seed": )" + std::to_string(seed) + "}", {0.3, ratio, 1e-4, 1000, seed}).first;
  };
  const std::string summary = "{\"collision_time\": 0.5, \"dt\": 0.02,\n \"label\": \"f\xc3\xa9" "e 'x'\"}";
  int k = 0;
  for (const char* outcome : {"arrest", "flow", "undecided", "failed"}) {
    ++k;
    const auto run = id(std::string("done-") + outcome, 0.1 * k, k);
    store.mark_running(run, "node-1", 100 + k);
    store.mark_done(run, result(outcome, 0.01 * k, summary), series(0.01 * k));
  }
  store.add_run(other, "done-flow", "{}", at);  // shared
  id("queued", 0.5, 1);
  store.mark_running(id("running", 0.5, 2), "node-2", 7);
  const auto failed = id("failed", 0.5, 3);
  store.mark_running(failed, "node-2", 8);
  store.mark_failed(failed, "crashed:\nsignal 9");
  const auto retried = id("retried", 0.6, 1);
  store.mark_running(retried, "node-3", 9);
  store.requeue(retried, "interrupted: checkpoint written", Store::Attempt::kRefunded);
  store.add_run(other, "other-only", "{}", {0.0, 0.0, 1e-3, 500, 1});
  store.replace_critical_values(quick, {{0.3, 1e-4, 1000, "mu_c", 0.41, 0.02, "", "bracket 0.4..0.42"},
                                        {0.3, 1e-4, 1000, "phi_c", std::nullopt, 0, "> 0.45", "no flow side"},
                                        with_intervals()});
  store.add_refined_runs(quick, {{"refined", "{}", {0.3, 0.35, 1e-4, 1000, 4}}},
                         {{{0.3, 0.35, 1e-4, 1000, 4}, 1, 0, "likelihood", "95% interval on x_c 0.3 .. 0.4 'x'"}});
}

void expect_same_runs(const std::vector<RunRecord>& got, const std::vector<RunRecord>& expected) {
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].id, expected[k].id);
    EXPECT_EQ(got[k].hash, expected[k].hash);
    EXPECT_EQ(got[k].spec_json, expected[k].spec_json);
    EXPECT_EQ(got[k].at.stress_ratio, expected[k].at.stress_ratio);
    EXPECT_EQ(got[k].at.seed, expected[k].at.seed);
    EXPECT_EQ(got[k].status, expected[k].status) << got[k].hash;
    EXPECT_EQ(got[k].attempts, expected[k].attempts) << got[k].hash;
    EXPECT_EQ(got[k].error, expected[k].error) << got[k].hash;
    EXPECT_EQ(got[k].worker_host, expected[k].worker_host);
    EXPECT_EQ(got[k].worker_pid, expected[k].worker_pid);
  }
}

void expect_same_measured(const std::vector<Measured>& got, const std::vector<Measured>& expected) {
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(got[i].mean == expected[i].mean || (std::isnan(got[i].mean) && std::isnan(expected[i].mean))) << i;
    EXPECT_TRUE(got[i].error == expected[i].error || (std::isnan(got[i].error) && std::isnan(expected[i].error))) << i;
  }
}

void expect_same_store(const std::string& got_path, const std::string& expected_path) {
  const Store got = Store::open(got_path, Store::Mode::kReadOnly);
  const Store expected = Store::open(expected_path, Store::Mode::kReadOnly);
  ASSERT_EQ(got.campaign_names(), expected.campaign_names());
  for (const std::string& name : expected.campaign_names()) {
    const auto id = *expected.find_campaign(name);
    ASSERT_EQ(got.find_campaign(name).value_or(-1), id);
    EXPECT_EQ(got.campaign_config(id), expected.campaign_config(id));
    expect_same_runs(got.runs(id), expected.runs(id));
    for (const RunRecord& run : expected.runs(id)) {
      const auto a = got.result(run.id), b = expected.result(run.id);
      ASSERT_EQ(a.has_value(), b.has_value()) << run.hash;
      if (!b) continue;
      EXPECT_EQ(a->outcome, b->outcome);
      EXPECT_EQ(a->t_arrest_tc, b->t_arrest_tc);
      expect_same_measured(a->measured, b->measured);
      EXPECT_EQ(a->strain, b->strain);
      EXPECT_EQ(a->steps, b->steps);
      EXPECT_EQ(a->summary_json, b->summary_json) << "newlines, quotes and UTF-8 kept";
    }
    const StatusCounts c = got.counts(id), d = expected.counts(id);
    EXPECT_EQ(std::tie(c.queued, c.running, c.done, c.failed, c.lost), std::tie(d.queued, d.running, d.done, d.failed, d.lost))
        << "the run counts rebuilt on restore";
    const auto runs = got.done_runs(id), want = expected.done_runs(id);
    ASSERT_EQ(runs.size(), want.size());
    for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(runs[k].duration_tc, want[k].duration_tc) << "durations rebuilt";
    const auto values = got.critical_values(id), expected_values = expected.critical_values(id);
    ASSERT_EQ(values.size(), expected_values.size());
    for (std::size_t k = 0; k < values.size(); ++k) {
      EXPECT_EQ(values[k].method, expected_values[k].method);
      EXPECT_EQ(values[k].value, expected_values[k].value);
      EXPECT_EQ(values[k].low68, expected_values[k].low68);
      EXPECT_EQ(values[k].high68, expected_values[k].high68);
      EXPECT_EQ(values[k].low95, expected_values[k].low95);
      EXPECT_EQ(values[k].high95, expected_values[k].high95);
      EXPECT_EQ(values[k].settings, expected_values[k].settings);
      EXPECT_EQ(values[k].note, expected_values[k].note);
    }
  }
  const char* series = "SELECT run_id, time_tc, phi, mu, p, gdot, I, Z FROM timeseries ORDER BY run_id, time_tc";
  EXPECT_EQ(got.query(series).rows, expected.query(series).rows);
  EXPECT_TRUE(got.integrity_ok());
}

TEST_F(Dump, ARoundTripKeepsEveryRecordAndDumpsToTheSameBytes) {
  fill(file("a.sqlite"));
  const std::string dump = dump_of(file("a.sqlite"));
  EXPECT_EQ(dump_of(file("a.sqlite")), dump) << "the same database, the same bytes";
  const std::string dump_file = write("a.sql", dump);
  restore_database(dump_file, file("b.sqlite"));
  EXPECT_EQ(dump_of(file("b.sqlite")), dump) << "restored, it dumps to the same bytes";
  expect_same_store(file("b.sqlite"), file("a.sqlite"));
  EXPECT_EQ(Store::open(file("b.sqlite"), Store::Mode::kReadOnly).query("SELECT group_concat(version) FROM schema_migrations").rows[0][0],
            "1,2,3,4,5,6,7,8");
}

TEST_F(Dump, IsOneLinePerRowBetweenAHeaderAndACountingLastLine) {
  fill(file("a.sqlite"));
  std::istringstream lines(dump_of(file("a.sqlite")));
  std::vector<std::string> all;
  for (std::string line; std::getline(lines, line);) all.push_back(line);
  ASSERT_GE(all.size(), 3u);
  EXPECT_EQ(all.front(), "-- flowarrest campaign dump, schema version 8, tables: campaigns runs campaign_runs results "
                         "timeseries critical_values refinement_points");
  EXPECT_EQ(all.back(), "-- end of flowarrest campaign dump: " + std::to_string(all.size() - 2) + " rows");
  for (std::size_t k = 1; k + 1 < all.size(); ++k) EXPECT_EQ(all[k].rfind("INSERT INTO ", 0), 0u) << all[k];
  const std::string text = dump_of(file("a.sqlite"));
  EXPECT_NE(text.find("'{'||char(10)||'  \"name\": \"quick\",'||char(10)"), std::string::npos) << "newlines spliced in";
  EXPECT_NE(text.find("'other''s'"), std::string::npos) << "quotes doubled";
  EXPECT_NE(text.find(",1e999,"), std::string::npos) << "+inf";
  EXPECT_NE(text.find(",-1e999,"), std::string::npos) << "-inf";
  EXPECT_NE(text.find(",0.30000000000000004,"), std::string::npos) << "the shortest exact decimal";
  EXPECT_NE(text.find("INSERT INTO campaign_runs VALUES(1,1);"), std::string::npos);
  EXPECT_EQ(text.find("campaign_status_counts"), std::string::npos) << "derived: rebuilt on restore";
  EXPECT_EQ(text.find("result_durations"), std::string::npos) << "derived: rebuilt on restore";
  EXPECT_EQ(text.find("INSERT INTO schema_migrations"), std::string::npos) << "written by the migrations";
}

// SQLite itself reads each line as the same row, so the dump is plain SQL, and what restore reads
// from it is what SQLite would.
TEST_F(Dump, IsSqlThatSqliteReadsAsTheSameRows) {
  fill(file("a.sqlite"));
  const std::string dump = dump_of(file("a.sqlite"));
  {
    SQLite::Database raw(file("b.sqlite"), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    internal::migrate_schema(raw, 0, 8);
    raw.exec("PRAGMA foreign_keys = ON");
    raw.exec(dump);
  }
  EXPECT_EQ(dump_of(file("b.sqlite")), dump);
}

TEST_F(Dump, LeavesTheTimeSeriesOutOnRequest) {
  fill(file("a.sqlite"));
  const std::string dump = dump_of(file("a.sqlite"), DumpOptions{false});
  EXPECT_EQ(dump.find("INSERT INTO timeseries"), std::string::npos);
  EXPECT_EQ(dump.rfind("-- flowarrest campaign dump, schema version 8, tables: campaigns runs campaign_runs results "
                       "critical_values refinement_points\n", 0),
            0u);
  restore_database(write("a.sql", dump), file("b.sqlite"));
  const Store restored = Store::open(file("b.sqlite"), Store::Mode::kReadOnly);
  EXPECT_EQ(restored.query("SELECT count(*) FROM timeseries").rows[0][0], "0");
  EXPECT_EQ(restored.query("SELECT count(*) FROM results").rows[0][0], "4");
  EXPECT_EQ(dump_of(file("b.sqlite"), DumpOptions{false}), dump);
}

// A dump of version 4, as a version 4 build would have written it: restored at version 4 and
// migrated, its critical values are the bracket's and its runs get their durations.
TEST_F(Dump, AnOlderVersionsDumpIsRestoredAndMigrated) {
  const std::string dump =
      "-- flowarrest campaign dump, schema version 4, tables: campaigns runs campaign_runs results critical_values\n"
      "INSERT INTO campaigns VALUES(1,'sweep','{}','2025-01-31T12:00:00.000Z','2025-01-31T12:00:00.000Z');\n"
      "INSERT INTO runs VALUES(1,'a','{}',0.3,0.2,0.0001,1000,1,'done',1,'2025-01-31T12:00:00.000Z',NULL,NULL,NULL,NULL,NULL);\n"
      "INSERT INTO campaign_runs VALUES(1,1);\n"
      "INSERT INTO results VALUES(1,'arrest',120.5," + [] {
        std::string measured;
        for (std::size_t i = 0; i < 2 * kMeasuredNames.size(); ++i) measured += "0.5,";
        return measured;
      }() + "0.1,5000,1.0,'{\"collision_time\": 0.5, \"dt\": 0.02}');\n"
      "INSERT INTO critical_values VALUES(1,1,0.3,0.0001,1000,'mu_c',0.41,0.02,'','bracket','2025-01-31T12:00:00.000Z');\n"
      "-- end of flowarrest campaign dump: 5 rows\n";
  restore_database(write("v4.sql", dump), file("b.sqlite"));
  const Store store = Store::open(file("b.sqlite"), Store::Mode::kReadOnly);
  const auto values = store.critical_values(1);
  ASSERT_EQ(values.size(), 1u);
  EXPECT_EQ(values[0].method, "bracket");
  EXPECT_EQ(values[0].value, 0.41);
  ASSERT_EQ(store.done_runs(1).size(), 1u);
  EXPECT_DOUBLE_EQ(store.done_runs(1)[0].duration_tc, 200.0);
  EXPECT_EQ(store.counts(1).done, 1);
}

// The error is one line that starts with `where` and says `expected`, and nothing is left at
// the new database's path or beside it.
void expect_refused(const std::function<void()>& restore, const fs::path& dir, const std::string& where,
                    const std::string& expected) {
  const auto before = std::distance(fs::directory_iterator(dir), fs::directory_iterator());
  try {
    restore();
    ADD_FAILURE() << "restored; expected a refusal saying: " << expected;
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(where, 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(dir / "new.sqlite"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), before) << "something left behind";
}

struct BadDump {
  std::string name, text;
  int line;  // 0: the message names the file alone
  std::string expected;
};

const std::string kHeader = "-- flowarrest campaign dump, schema version 5, tables: campaigns runs campaign_runs\n";
const std::string kCampaign = "INSERT INTO campaigns VALUES(1,'c','{}','t','t');\n";
const std::string kRun =
    "INSERT INTO runs VALUES(1,'h','{}',0.3,0.2,0.0001,1000,1,'queued',0,'t',NULL,NULL,NULL,NULL,NULL);\n";

std::vector<BadDump> bad_dumps() {
  return {
      {"empty", "", 0, "empty: not a flowarrest campaign dump"},
      {"not_a_dump", "PRAGMA foo;\n", 1, "not a flowarrest campaign dump"},
      {"sqlite_shell_dump", "PRAGMA foreign_keys=OFF;\nBEGIN TRANSACTION;\n", 1, "not a flowarrest campaign dump"},
      {"newer_schema", "-- flowarrest campaign dump, schema version 9, tables: campaigns\n", 1,
       "schema version 9 is newer than this build's 8"},
      {"version_zero", "-- flowarrest campaign dump, schema version 0, tables: campaigns\n", 1, "is not a version"},
      {"version_text", "-- flowarrest campaign dump, schema version five, tables: campaigns\n", 1, "is not a version"},
      {"unknown_table_in_header", "-- flowarrest campaign dump, schema version 5, tables: campaigns notes\n", 1,
       "table 'notes' is not one a dump of schema version 5 holds"},
      {"derived_table_in_header", "-- flowarrest campaign dump, schema version 5, tables: schema_migrations\n", 1,
       "table 'schema_migrations' is not one"},
      {"table_listed_twice", "-- flowarrest campaign dump, schema version 5, tables: runs runs\n", 1, "listed twice"},
      {"delete", kHeader + kCampaign + "DELETE FROM campaigns;\n", 3, "not an INSERT statement"},
      {"drop", kHeader + "DROP TABLE runs;\n", 2, "not an INSERT statement"},
      {"two_statements", kHeader + "INSERT INTO campaigns VALUES(1,'c','{}','t','t'); DELETE FROM runs;\n", 2,
       "more than one statement on the line"},
      {"insert_select", kHeader + "INSERT INTO campaigns SELECT * FROM campaigns;\n", 2, "without VALUES("},
      {"function_call", kHeader + "INSERT INTO campaigns VALUES(1,load_extension('x'),'{}','t','t');\n", 2,
       "not a value"},
      {"unknown_table", kHeader + "INSERT INTO sqlite_master VALUES(1);\n", 2, "not a table the dump's header lists"},
      {"derived_table", kHeader + "INSERT INTO campaign_status_counts VALUES(1,'queued',5);\n", 2,
       "not a table the dump's header lists"},
      {"table_not_in_header", kHeader + "INSERT INTO timeseries VALUES(1,0.0,NULL,NULL,NULL,NULL,NULL,NULL);\n", 2,
       "not a table the dump's header lists"},
      {"too_few_values", kHeader + "INSERT INTO campaigns VALUES(1,'c');\n", 2, "2 values for its 5 columns"},
      {"unterminated_text", kHeader + "INSERT INTO campaigns VALUES(1,'c,'{}','t','t');\n", 2, ""},
      {"bad_number", kHeader + "INSERT INTO campaigns VALUES(1.2.3,'c','{}','t','t');\n", 2, "not a number: '1.2.3'"},
      {"no_closing", kHeader + "INSERT INTO campaigns VALUES(1,'c','{}','t','t'\n", 2, "the values do not end in );"},
      {"missing_parent", kHeader + kCampaign + "INSERT INTO campaign_runs VALUES(1,7);\n", 3,
       "INSERT INTO campaign_runs: FOREIGN KEY constraint failed"},
      {"bad_status", kHeader + kCampaign +
                         "INSERT INTO runs VALUES(1,'h','{}',0.3,0.2,0.0001,1000,1,'bogus',0,'t',NULL,NULL,NULL,NULL,NULL);\n",
       3, "CHECK constraint failed"},
      {"duplicate_row", kHeader + kCampaign + kCampaign, 3, "UNIQUE constraint failed"},
      {"cut_short", kHeader + kCampaign + kRun, 3, "the dump ends without its last line"},
      {"cut_mid_line", kHeader + kCampaign + kRun.substr(0, 40), 3, ""},
      {"wrong_count", kHeader + kCampaign + kRun + "-- end of flowarrest campaign dump: 3 rows\n", 4,
       "the dump holds 2 rows where its last line counts 3"},
      {"after_the_end", kHeader + kCampaign + "-- end of flowarrest campaign dump: 1 rows\n" + kRun, 4,
       "more after the dump's last line"},
  };
}

TEST_F(Dump, EveryDumpThatCannotBeRestoredIsRefusedWithItsLineAndLeavesNothing) {
  for (const BadDump& bad : bad_dumps()) {
    SCOPED_TRACE(bad.name);
    const std::string path = write(bad.name + ".sql", bad.text);
    const std::string where = bad.line == 0 ? path + ": " : path + ":" + std::to_string(bad.line) + ": ";
    expect_refused([&] { restore_database(path, file("new.sqlite")); }, dir_, where, bad.expected);
  }
}

TEST_F(Dump, ADumpThatIsWholeButForItsLineEndsIsRestored) {
  fill(file("a.sqlite"));
  std::string dump = dump_of(file("a.sqlite"));
  std::string crlf;
  for (char c : dump) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  restore_database(write("crlf.sql", crlf + "\n\n"), file("b.sqlite"));
  EXPECT_EQ(dump_of(file("b.sqlite")), dump) << "a checkout's CRLF line ends and trailing blank lines";
}

TEST_F(Dump, RestoreRefusesAnExistingDatabaseAndAMissingDump) {
  fill(file("a.sqlite"));
  const std::string dump = write("a.sql", dump_of(file("a.sqlite")));
  write("new.sqlite", "precious");
  try {
    restore_database(dump, file("new.sqlite"));
    ADD_FAILURE() << "replaced an existing file";
  } catch (const StoreError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file("new.sqlite") + ": already exists", 0), 0u) << e.what();
  }
  std::ifstream in(file("new.sqlite"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "precious");
  fs::remove(file("new.sqlite"));

  write("new.sqlite-wal", "stale");
  expect_refused([&] { restore_database(dump, file("new.sqlite")); }, dir_, file("new.sqlite") + ": ", "-wal is beside it");
  fs::remove(file("new.sqlite-wal"));

  expect_refused([&] { restore_database(file("missing.sql"), file("new.sqlite")); }, dir_, file("missing.sql") + ": ",
                 "cannot read: No such file or directory");
  expect_refused([&] { restore_database(dir_.string(), file("new.sqlite")); }, dir_, dir_.string() + ": ",
                 "is a directory");
  expect_refused([&] { restore_database(dump, file("no/such/dir/new.sqlite")); }, dir_,
                 file("no/such/dir/new.sqlite") + ": ", "cannot create it");
}

TEST_F(Dump, RefusesADatabaseItCannotReadAsStoreOpenDoes) {
  std::ostringstream out;
  write("garbage.sqlite", "not a database at all");
  EXPECT_THROW(dump_database(file("garbage.sqlite"), out), StoreError);
  EXPECT_THROW(dump_database(file("missing.sqlite"), out), StoreError);
  EXPECT_TRUE(out.str().empty()) << "nothing written";
  EXPECT_FALSE(fs::exists(file("missing.sqlite")));
}

}  // namespace
}  // namespace flowarrest::db
