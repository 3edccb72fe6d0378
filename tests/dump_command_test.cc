// `flowarrest campaign dump` and `campaign restore` through the real program: a campaign
// dumped part-way, restored elsewhere and resumed is finished there, reusing every run done
// before; and bad input is one line, exit status 2, with nothing created or changed.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "campaign/campaign_config.h"
#include "campaign/campaign_manager.h"
#include "db/store.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Two seeds at each stress ratio, mu_s = 0.3, 120 spheres: runs of a few seconds.
json tiny_campaign(std::vector<double> ratios) {
  return {{"name", "tiny"},
          {"base", {{"start", {{"kind", "random"}, {"phi", 0.1}}}, {"sample_every", 200}}},
          {"sweep", {{"mu_s", {0.3}}, {"stress_ratio", ratios}, {"pressure", {1e-4}}, {"N", {120}}, {"seeds", 2}}},
          {"duration_tc", 800},
          {"refinement", {{"max_points", 0}}},
          {"executor", {{"workers", 2}}}};
}

class DumpCommand : public testing::CliScratchTest {
 protected:
  DumpCommand() : CliScratchTest("dump_command") {}
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
};

TEST_F(DumpCommand, ACampaignDumpedPartWayIsFinishedByResumeWhereItIsRestored) {
  const std::string first = path("first.sqlite");
  write_config("c.json", tiny_campaign({0.1, 0.8}).dump());
  ASSERT_EQ(run_cli({"campaign", "launch", path("c.json"), "--db", first, "--quiet"}).status, 0);
  {  // The campaign extended by a state point, one of whose runs is under way when it is dumped.
    db::Store store = db::Store::open(first);
    plan_campaign(store, parse_campaign_config(tiny_campaign({0.1, 0.8, 0.4}).dump(), "c.json"));
    const auto id = *store.find_campaign("tiny");
    store.mark_running(store.runs(id, db::RunStatus::kQueued).front().id, "gone-machine", 1);
  }
  const auto dumped = run_cli({"campaign", "dump", "--db", first, "--out", path("tiny.sql")});
  ASSERT_EQ(dumped.status, 0) << dumped.err;
  EXPECT_EQ(run_cli({"campaign", "dump", "--db", first}).out, testing::read_text(path("tiny.sql")))
      << "--out holds what standard output gets";

  fs::create_directories(dir_ / "elsewhere");
  const std::string restored = path("elsewhere/tiny.sqlite");
  const auto r = run_cli({"campaign", "restore", path("tiny.sql"), "--db", restored});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("campaign 'tiny': 1 runs queued, 1 running, 4 done, 0 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("continue with: flowarrest campaign resume --db " + restored), std::string::npos) << r.out;

  const auto resumed = run_cli({"campaign", "resume", "--db", restored, "--quiet"});
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  const db::Store before = db::Store::open(first, db::Store::Mode::kReadOnly);
  const db::Store after = db::Store::open(restored, db::Store::Mode::kReadOnly);
  const auto id = *after.find_campaign("tiny");
  const auto runs = after.runs(id);
  ASSERT_EQ(runs.size(), 6u);
  for (const db::RunRecord& run : runs) {
    EXPECT_EQ(run.status, db::RunStatus::kDone) << run.hash << ": " << run.error;
    const auto earlier = before.run_by_hash(run.hash);
    ASSERT_TRUE(earlier);
    if (earlier->status != db::RunStatus::kDone) continue;
    EXPECT_EQ(run.attempts, earlier->attempts) << run.hash << ": a run done before the dump is not run again";
    EXPECT_EQ(after.result(run.id)->summary_json, before.result(earlier->id)->summary_json) << run.hash;
  }
  EXPECT_FALSE(after.critical_values(id).empty());
  EXPECT_TRUE(after.integrity_ok());
}

TEST_F(DumpCommand, ABadDumpIsOneLineNamingItsLineAndLeavesNoDatabase) {
  const std::string header = "-- flowarrest campaign dump, schema version 5, tables: campaigns\n";
  const struct {
    std::string name, text, where;
  } cases[] = {
      {"garbage.sql", "this is not a dump\n", ":1: not a flowarrest campaign dump"},
      {"newer.sql", "-- flowarrest campaign dump, schema version 99, tables: campaigns\n",
       ":1: schema version 99 is newer than this build's"},
      {"delete.sql", header + "DELETE FROM campaigns;\n", ":2: not an INSERT statement"},
      {"short.sql", header + "INSERT INTO campaigns VALUES(1,'c','{}','t','t');\n", ":2: the dump ends without"},
  };
  for (const auto& bad : cases) {
    write_config(bad.name, bad.text);
    const auto r = run_cli({"campaign", "restore", path(bad.name), "--db", path("new.sqlite")});
    testing::expect_usage_error(r, {path(bad.name) + bad.where});
    EXPECT_FALSE(fs::exists(path("new.sqlite"))) << bad.name;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 4 + 2)
      << "the dumps and the captured output only";
}

TEST_F(DumpCommand, RestoreRefusesADatabaseThatExists) {
  const std::string db = path("r.sqlite");
  db::Store::open(db).create_or_get_campaign("kept", "{}");
  ASSERT_EQ(run_cli({"campaign", "dump", "--db", db, "--out", path("r.sql")}).status, 0);
  const std::string bytes = testing::read_text(db);
  testing::expect_usage_error(run_cli({"campaign", "restore", path("r.sql"), "--db", db}), {db, "already exists"});
  EXPECT_EQ(testing::read_text(db), bytes);
}

TEST_F(DumpCommand, DumpRefusesWhatItCannotReadOrWriteAndKeepsThePreviousDump) {
  write_config("garbage.sqlite", "not a database");
  write_config("previous.sql", "the previous dump");
  testing::expect_usage_error(run_cli({"campaign", "dump", "--db", path("garbage.sqlite"), "--out", path("previous.sql")}),
                              {path("garbage.sqlite"), "not a flowarrest database"});
  EXPECT_EQ(testing::read_text(path("previous.sql")), "the previous dump");
  testing::expect_usage_error(run_cli({"campaign", "dump", "--db", path("missing.sqlite")}), {path("missing.sqlite")});
  EXPECT_FALSE(fs::exists(path("missing.sqlite")));
  const std::string db = path("r.sqlite");
  db::Store::open(db);
  testing::expect_usage_error(run_cli({"campaign", "dump", "--db", db, "--out", path("no/such/dir/r.sql")}),
                              {"--out " + path("no/such/dir/r.sql"), "cannot write"});
  testing::expect_usage_error(run_cli({"campaign", "restore", "--db", path("new.sqlite")}), {"DUMP"});
  EXPECT_FALSE(fs::exists(path("new.sqlite")));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path() << " left behind";
  }
}

TEST_F(DumpCommand, HelpNamesBothCommands) {
  const auto r = run_cli({"campaign", "--help"});
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("dump"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("restore"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace flowarrest
