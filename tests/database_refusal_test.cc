// Every command that opens --db, against every kind of database it must refuse: exit status
// 2, one "error: ..." line naming the file, and the file left as it was, with no -wal, -shm or
// -journal beside it that was not there before. The matrix (commands x bad databases) is
// generated; the cases the README documents otherwise (launch makes a missing or empty file a
// database, sync with another manager at work does nothing) are tested for what they are.
#include <SQLiteCpp/Database.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "db/store.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Where a case keeps its database (and nothing else, so that a listing of it shows whatever a
// command left behind) and where the command's other files go.
struct Paths {
  fs::path db_dir, db, config, scratch;
};

// A command of the program that opens --db.
struct DatabaseCommand {
  std::string name;
  std::function<std::vector<std::string>(const Paths&)> args;
  bool writes = false;  // opens the database for writing (launch, resume, sync)
};

std::vector<DatabaseCommand> database_commands() {
  const std::string reference = testing::source_path("configs/paper_values.json");
  return {
      {"launch", [](const Paths& p) { return std::vector<std::string>{"campaign", "launch", p.config.string(), "--db", p.db.string(), "--quiet"}; }, true},
      {"resume", [](const Paths& p) { return std::vector<std::string>{"campaign", "resume", "--db", p.db.string(), "--quiet"}; }, true},
      {"sync", [](const Paths& p) { return std::vector<std::string>{"campaign", "sync", "--db", p.db.string()}; }, true},
      {"status", [](const Paths& p) { return std::vector<std::string>{"campaign", "status", "--db", p.db.string()}; }},
      {"query", [](const Paths& p) { return std::vector<std::string>{"query", "--db", p.db.string()}; }},
      {"query_sql", [](const Paths& p) { return std::vector<std::string>{"query", "--db", p.db.string(), "--sql", "SELECT 1"}; }},
      {"report_critical", [](const Paths& p) { return std::vector<std::string>{"report", "critical", "--db", p.db.string()}; }},
      {"report_figures", [](const Paths& p) { return std::vector<std::string>{"report", "figures", "--db", p.db.string(), "--out", (p.db_dir / "figures").string()}; }},
      {"report_all", [](const Paths& p) { return std::vector<std::string>{"report", "all", "--db", p.db.string(), "--out", (p.db_dir / "report").string()}; }},
      {"report_compare", [reference](const Paths& p) { return std::vector<std::string>{"report", "compare", "--db", p.db.string(), "--reference", reference}; }},
  };
}

// A scratch directory removed when the process ends.
struct ProcessScratch {
  fs::path dir = testing::scratch_dir("database_refusal_template");
  ~ProcessScratch() { fs::remove_all(dir); }
};

// A good flowarrest database with enough rows to span many pages, built once per process
// through the store and closed (so its WAL is checkpointed into it and removed).
const fs::path& good_database() {
  static const ProcessScratch scratch;
  static const fs::path path = [] {
    const fs::path file = scratch.dir / "good.sqlite";
    db::Store store = db::Store::open(file.string());
    const std::int64_t campaign = store.create_or_get_campaign("good", R"({"name": "good"})");
    for (int k = 0; k < 40; ++k) {
      const auto run = store.add_run(campaign, "hash" + std::to_string(k), R"({"seed": )" + std::to_string(k) + "}",
                                     {0.3, 0.01 * k, 1e-4, 120, 1 + k % 2}).first;
      db::ResultRecord r;
      r.outcome = k < 20 ? "arrest" : "flow";
      r.measured.assign(db::kMeasuredNames.size(), {0.5 + 1e-3 * k, 1e-3});
      r.summary_json = json{{"outcome", r.outcome}, {"padding", std::string(500, 'x')}}.dump();
      std::vector<db::TimeseriesPoint> series;
      for (int t = 0; t < 100; ++t) series.push_back({1.0 * t, 0.6, 0.1, 1e-4, 1e-3, 1e-2, 4.0 + k, 0, 0, 0, 0});
      store.mark_running(run, "host", 1);
      store.mark_done(run, r, series);
    }
    return file;
  }();
  return path;
}

std::int64_t size_of(const fs::path& p) { return static_cast<std::int64_t>(fs::file_size(p)); }

void copy_truncated(const fs::path& to, std::int64_t size) {
  fs::copy_file(good_database(), to, fs::copy_options::overwrite_existing);
  fs::resize_file(to, static_cast<std::uintmax_t>(size));
}

// A database a command must refuse, how to make it at `db`, and what its error says besides
// the file's name.
struct BadDatabase {
  std::string name;
  std::function<void(const fs::path& db)> make;
  std::string says;
};

std::vector<BadDatabase> bad_databases() {
  return {
      {"missing", [](const fs::path&) {}, "no such database"},
      {"empty", [](const fs::path& db) { testing::write_text(db, ""); }, "empty"},
      {"a_directory", [](const fs::path& db) { fs::create_directory(db); }, "directory"},
      {"garbage", [](const fs::path& db) {
         std::mt19937_64 random(20240601);
         std::string bytes(8192, '\0');
         for (char& c : bytes) c = static_cast<char>(random() & 0xFF);
         testing::write_text(db, bytes);
       }, "not a flowarrest database"},
      {"text", [](const fs::path& db) { testing::write_text(db, "mu_s,stress_ratio\n0.3,0.1\n"); }, "not a flowarrest database"},
      {"sqlite_header_then_garbage", [](const fs::path& db) {
         std::string bytes = testing::read_text(good_database()).substr(0, 16);
         std::mt19937_64 random(7);
         for (int k = 0; k < 4096 - 16; ++k) bytes += static_cast<char>(random() & 0xFF);
         testing::write_text(db, bytes);
       }, "not a flowarrest database"},
      {"foreign_sqlite", [](const fs::path& db) {
         SQLite::Database other(db.string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
         other.exec("CREATE TABLE measurements (t REAL, value REAL); INSERT INTO measurements VALUES (1, 2)");
       }, "not a flowarrest database"},
      {"foreign_sqlite_in_wal_mode", [](const fs::path& db) {
         SQLite::Database other(db.string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
         other.exec("PRAGMA journal_mode = WAL; CREATE TABLE measurements (t REAL); INSERT INTO measurements VALUES (1)");
       }, "not a flowarrest database"},
      {"newer_schema", [](const fs::path& db) {
         fs::copy_file(good_database(), db);
         SQLite::Database newer(db.string(), SQLite::OPEN_READWRITE);
         const int version = db::Store::schema_version() + 1;
         // As a later build would record it: a row in the log and the header's user_version.
         newer.exec("INSERT INTO schema_migrations (version, description) VALUES (" + std::to_string(version) +
                    ", 'from a later build')");
         newer.exec("PRAGMA user_version = " + std::to_string(version));
       }, "newer than this build's"},
      {"truncated_in_the_header", [](const fs::path& db) { copy_truncated(db, 60); }, "not a flowarrest database"},
      {"truncated_to_one_page", [](const fs::path& db) { copy_truncated(db, 4096); }, "truncated"},
      {"truncated_to_half", [](const fs::path& db) { copy_truncated(db, size_of(good_database()) / 2); }, "truncated"},
      {"truncated_by_a_page", [](const fs::path& db) { copy_truncated(db, size_of(good_database()) - 4096); }, "truncated"},
      {"truncated_by_a_byte", [](const fs::path& db) { copy_truncated(db, size_of(good_database()) - 1); }, "truncated"},
  };
}

struct RefusalCase {
  DatabaseCommand command;
  BadDatabase database;
};
void PrintTo(const RefusalCase& c, std::ostream* os) { *os << c.command.name << " x " << c.database.name; }

// Every command against every bad database, but for what launch documents: a missing or an
// empty file becomes a new database (tested below).
std::vector<RefusalCase> refusal_matrix() {
  std::vector<RefusalCase> cases;
  for (const DatabaseCommand& command : database_commands()) {
    for (const BadDatabase& database : bad_databases()) {
      if (command.name == "launch" && (database.name == "missing" || database.name == "empty")) continue;
      cases.push_back({command, database});
    }
  }
  return cases;
}

// Every file under `dir`, with its bytes ("<dir>" for a directory).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(entry.path(), dir).string();
    files[name] = entry.is_directory() ? "<dir>" : testing::read_text(entry.path());
  }
  return files;
}

// Tiny and quick: one state point, one seed, a short run.
json tiny_campaign() {
  return {{"name", "tiny"},
          {"base", {{"start", {{"kind", "random"}, {"phi", 0.1}}}, {"sample_every", 200}}},
          {"sweep", {{"mu_s", {0.3}}, {"stress_ratio", {0.1}}, {"pressure", {1e-4}}, {"N", {120}}, {"seeds", 1}}},
          {"duration_tc", 100},
          {"refinement", {{"max_points", 0}}},
          {"executor", {{"workers", 1}}}};
}

class DatabaseRefusal : public testing::CliScratchTest, public ::testing::WithParamInterface<RefusalCase> {
 protected:
  DatabaseRefusal() : CliScratchTest("database_refusal") {
    paths_.db_dir = dir_ / "database";
    fs::create_directories(paths_.db_dir);
    paths_.db = paths_.db_dir / "r.sqlite";
    paths_.config = write_config("tiny.json", tiny_campaign().dump());
    paths_.scratch = dir_;
  }
  testing::CliResult run(const DatabaseCommand& command) const {
    std::string line = testing::shell_quote(FLOWARREST_BINARY);
    for (const std::string& word : command.args(paths_)) line += " " + testing::shell_quote(word);
    return testing::run_shell(line, dir_);
  }
  Paths paths_;
};

// The manager's lock file is the one thing a writing command may leave next to the database:
// it is how the next manager knows whether this one is still at work.
std::map<std::string, std::string> without_lock_file(std::map<std::string, std::string> files) {
  files.erase("r.sqlite.lock");
  return files;
}

TEST_P(DatabaseRefusal, IsExitTwoOneLineNamingTheFileAndLeavesItAsItWas) {
  const RefusalCase& c = GetParam();
  c.database.make(paths_.db);
  if (c.command.name == "sync") {
    // A Slurm campaign's settings, so that sync goes on to open the database.
    fs::create_directories(paths_.db_dir / "r.sqlite.runs" / "slurm");
    testing::write_text(paths_.db_dir / "r.sqlite.runs" / "slurm" / "settings.json", "{}\n");
  }
  const auto before = snapshot(paths_.db_dir);
  const testing::CliResult r = run(c.command);
  testing::expect_usage_error(r, {paths_.db.string(), c.database.says});
  const auto after = snapshot(paths_.db_dir);
  EXPECT_EQ(c.command.writes ? without_lock_file(after) : after, before)
      << "the database or its directory changed (a -wal, -shm or -journal left behind, or other files)";
}

std::string refusal_name(const ::testing::TestParamInfo<RefusalCase>& info) {
  return info.param.command.name + "_x_" + info.param.database.name;
}

INSTANTIATE_TEST_SUITE_P(EveryCommandEveryBadDatabase, DatabaseRefusal, ::testing::ValuesIn(refusal_matrix()),
                         refusal_name);

// What lets a later build refuse this build's files from their header, and this build a
// later one's: the schema version, in user_version.
TEST(DatabaseHeader, RecordsTheSchemaVersionInUserVersion) {
  const fs::path dir = testing::scratch_dir("database_header");
  const fs::path file = dir / "r.sqlite";
  db::Store::open(file.string());
  const std::string header = testing::read_text(file).substr(0, 100);
  const auto byte = [&](int k) { return static_cast<unsigned char>(header.at(static_cast<std::size_t>(k))); };
  EXPECT_EQ(byte(60) << 24 | byte(61) << 16 | byte(62) << 8 | byte(63), db::Store::schema_version());
  fs::remove_all(dir);
}

class DatabaseAcceptance : public testing::CliScratchTest {
 protected:
  DatabaseAcceptance() : CliScratchTest("database_acceptance") {}
};

// As README documents: launch makes a missing or an empty file a database, and runs the
// campaign in it.
TEST_F(DatabaseAcceptance, LaunchMakesAMissingOrAnEmptyFileADatabase) {
  const fs::path config = write_config("tiny.json", tiny_campaign().dump());
  for (const bool empty : {false, true}) {
    const fs::path db = dir_ / (empty ? "empty.sqlite" : "missing.sqlite");
    if (empty) testing::write_text(db, "");
    const testing::CliResult r = run_cli({"campaign", "launch", config.string(), "--db", db.string(), "--quiet"});
    ASSERT_EQ(r.status, 0) << r.err;
    const db::Store store = db::Store::open(db.string(), db::Store::Mode::kReadOnly);
    EXPECT_EQ(store.counts(*store.find_campaign("tiny")).done, 1);
  }
}

// A manager that holds the database, frozen (SIGSTOP) so that its files cannot change while
// the others try: launch and resume are refused, sync does nothing and says so, and the
// readers work as they always do.
TEST_F(DatabaseAcceptance, ADatabaseHeldByAnotherManagerIsRefusedToOtherManagersOnly) {
  json slow = tiny_campaign();
  slow["base"]["protocol"] = {{"kind", "stress"}, {"cell_dof", "volume+shear"}};
  slow["sweep"]["stress_ratio"] = {0.45};  // flows, and holds together
  slow["duration_tc"] = 1e5;               // still running when the others try
  const fs::path config = write_config("slow.json", slow.dump());
  const fs::path db_dir = dir_ / "database";
  fs::create_directories(db_dir);
  const fs::path db = db_dir / "r.sqlite";
  const pid_t manager = fork();
  ASSERT_GE(manager, 0);
  if (manager == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    dup2(null, STDERR_FILENO);
    execl(FLOWARREST_BINARY, FLOWARREST_BINARY, "campaign", "launch", config.c_str(), "--db", db.c_str(), "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto running = [&] {
    if (!fs::exists(db)) return false;
    try {
      return db::Store::open(db.string(), db::Store::Mode::kReadOnly).counts(1).running == 1;
    } catch (const db::StoreError&) {
      return false;  // not created yet
    }
  };
  int wait_status = 0;
  for (int k = 0; k < 3000 && !running(); ++k) {
    ASSERT_EQ(waitpid(manager, &wait_status, WNOHANG), 0) << "the first manager ended before it held the database";
    ::usleep(20000);
  }
  ASSERT_TRUE(running()) << "the first manager never started its run";
  ASSERT_EQ(kill(manager, SIGSTOP), 0);
  fs::create_directories(db_dir / "r.sqlite.runs" / "slurm");
  testing::write_text(db_dir / "r.sqlite.runs" / "slurm" / "settings.json", "{}\n");
  const auto database_files = [&] {
    std::map<std::string, std::string> files;
    for (const char* suffix : {"", "-wal", "-journal"}) {
      const fs::path f = db.string() + suffix;
      if (fs::exists(f)) files[f.filename().string()] = testing::read_text(f);
    }
    return files;
  };
  const auto before = database_files();
  const std::string held = "another campaign manager is running on this database";
  testing::expect_usage_error(run_cli({"campaign", "launch", config.string(), "--db", db.string(), "--quiet"}),
                              {db.string(), held});
  testing::expect_usage_error(run_cli({"campaign", "resume", "--db", db.string(), "--quiet"}), {db.string(), held});
  const testing::CliResult sync = run_cli({"campaign", "sync", "--db", db.string()});
  EXPECT_EQ(sync.status, 0) << sync.err;
  EXPECT_NE(sync.err.find("nothing done"), std::string::npos) << sync.err;
  EXPECT_NE(sync.err.find(db.string()), std::string::npos) << sync.err;
  EXPECT_EQ(database_files(), before) << "a refused manager changed the database";
  const testing::CliResult status = run_cli({"campaign", "status", "--db", db.string()});
  EXPECT_EQ(status.status, 0) << status.err;
  EXPECT_NE(status.out.find("1 running"), std::string::npos) << status.out;
  const testing::CliResult query = run_cli({"query", "--db", db.string(), "--sql", "SELECT count(*) FROM runs"});
  EXPECT_EQ(query.status, 0) << query.err;
  kill(manager, SIGCONT);
  kill(manager, SIGTERM);  // stops its worker with a checkpoint
  waitpid(manager, &wait_status, 0);
  EXPECT_TRUE(WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 3) << "the first manager was interrupted cleanly";
}

}  // namespace
}  // namespace flowarrest
