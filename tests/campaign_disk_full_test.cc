// A campaign whose disk fills up under it: the manager stops with one line and exit status 1,
// nothing recorded is lost, and once there is room again `campaign resume` finishes the
// campaign with the results of one that ran without trouble. The database and the runs live
// on a small tmpfs mounted for the test, so it needs root (CI runs as root); elsewhere it is
// skipped with a message.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "db/store.h"
#include "tests/campaign_record.h"
#include "tests/cli_support.h"
#include "tests/process_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Two boundaries' worth of runs, long enough that some are under way when the disk fills.
json disk_campaign() {
  return {{"name", "disk"},
          {"base",
           {{"start", {{"kind", "random"}, {"phi", 0.1}}},
            {"protocol", {{"kind", "stress"}, {"cell_dof", "volume+shear"}}},
            {"sample_every", 100},
            {"checkpoint_every", 1000}}},
          {"sweep", {{"mu_s", {0.3}}, {"stress_ratio", {0.1, 0.5, 0.8}}, {"pressure", {1e-4}}, {"N", {120}}, {"seeds", 2}}},
          {"duration_tc", 1500},
          {"refinement", {{"max_points", 0}}},
          {"executor", {{"workers", 2}, {"max_attempts", 3}}}};
}

class CampaignDiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir("campaign_disk_full");
    disk_ = dir_ / "disk";
    fs::create_directories(disk_);
    if (mount("tmpfs", disk_.c_str(), "tmpfs", 0, "size=32m") != 0) {
      GTEST_SKIP() << "cannot mount a tmpfs here (needs root): a campaign on a full disk is not tested";
    }
    mounted_ = true;
    testing::write_text(dir_ / "disk.json", disk_campaign().dump());
  }
  void TearDown() override {
    if (mounted_) umount2(disk_.c_str(), MNT_DETACH);
    fs::remove_all(dir_);
  }
  std::vector<std::string> launch(const fs::path& db) const {
    return {"campaign", "launch", (dir_ / "disk.json").string(), "--db", db.string(), "--quiet"};
  }

  // Writes into `filler` until the disk refuses more.
  void fill_the_disk() const {
    std::ofstream filler(disk_ / "filler", std::ios::binary);
    const std::string block(4096, 'x');
    while (filler.write(block.data(), static_cast<std::streamsize>(block.size()))) filler.flush();
  }

  fs::path dir_, disk_;
  bool mounted_ = false;
};

std::set<std::string> done_runs(const fs::path& db) {
  std::set<std::string> hashes;
  try {
    const db::Store store = db::Store::open(db.string(), db::Store::Mode::kReadOnly);
    for (const auto& row : store.query("SELECT hash FROM runs WHERE status = 'done'").rows) hashes.insert(row.at(0));
  } catch (const db::StoreError&) {
    // the launch has not made it a database yet
  }
  return hashes;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// What lives on the small disk: the database with its runs, or the runs alone (a work
// directory on a scratch file system), where a worker meets the full disk before the manager.
enum class SmallDiskHolds { kDatabaseAndRuns, kRunsOnly };

class CampaignOnAFullDisk : public CampaignDiskFull, public ::testing::WithParamInterface<SmallDiskHolds> {};

TEST_P(CampaignOnAFullDisk, TheManagerStopsWithOneLineAndResumeFinishesTheCampaign) {
  const fs::path reference_db = dir_ / "reference.sqlite";
  {
    testing::ChildProcess reference(FLOWARREST_BINARY, launch(reference_db), dir_ / "reference.log");
    ASSERT_EQ(reference.wait(), 0) << testing::read_text(dir_ / "reference.log");
  }
  const bool runs_only = GetParam() == SmallDiskHolds::kRunsOnly;
  const fs::path db = runs_only ? dir_ / "r.sqlite" : disk_ / "r.sqlite";
  if (runs_only) {
    fs::create_directory(disk_ / "runs");
    fs::create_directory_symlink(disk_ / "runs", db.string() + ".runs");
  }
  std::set<std::string> done_before;
  {
    testing::ChildProcess manager(FLOWARREST_BINARY, launch(db), dir_ / "manager.out", dir_ / "manager.err");
    ASSERT_TRUE(testing::wait_until([&] { return done_runs(db).size() >= 2; }))
        << testing::read_text(dir_ / "manager.err");
    fill_the_disk();
    done_before = done_runs(db);
    ASSERT_LT(done_before.size(), 6u) << "the campaign ended before the disk filled";
    EXPECT_EQ(manager.wait(), 1) << "a full disk stops the campaign with status 1";
    const auto err = lines_of(testing::read_text(dir_ / "manager.err"));
    ASSERT_EQ(err.size(), 1u) << testing::read_text(dir_ / "manager.err");
    std::cout << "the manager stopped with: " << err[0] << "\n";
    EXPECT_EQ(err[0].rfind("error: ", 0), 0u) << err[0];
    EXPECT_NE(err[0].find(runs_only ? "r.sqlite.runs/" : disk_.string()), std::string::npos)
        << "names the file: " << err[0];
    EXPECT_NE(err[0].find("resume --db " + db.string()), std::string::npos) << "says how to go on: " << err[0];
  }
  {
    const db::Store store = db::Store::open(db.string(), db::Store::Mode::kReadOnly);
    EXPECT_TRUE(store.integrity_ok());
    EXPECT_EQ(store.query("SELECT count(*) FROM runs WHERE status = 'failed'").rows.at(0).at(0), "0")
        << "no run is failed for want of space";
  }
  const auto done_after = done_runs(db);
  EXPECT_TRUE(std::includes(done_after.begin(), done_after.end(), done_before.begin(), done_before.end()))
      << "a run recorded done stays done";

  fs::remove(disk_ / "filler");
  const auto resumed = testing::run_shell(testing::flowarrest_command({"campaign", "resume", "--db", db.string(), "--quiet"}), dir_);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  testing::expect_same_record(testing::campaign_record(db), testing::campaign_record(reference_db));
  const db::Store store = db::Store::open(db.string(), db::Store::Mode::kReadOnly);
  EXPECT_TRUE(store.integrity_ok());
  EXPECT_EQ(store.query("SELECT count(*) FROM runs WHERE attempts > 1").rows.at(0).at(0), "0")
      << "the full disk counted as a failed attempt of a run";
}

INSTANTIATE_TEST_SUITE_P(DatabaseAndRunsOrRunsOnly, CampaignOnAFullDisk,
                         ::testing::Values(SmallDiskHolds::kDatabaseAndRuns, SmallDiskHolds::kRunsOnly),
                         [](const ::testing::TestParamInfo<SmallDiskHolds>& info) {
                           return info.param == SmallDiskHolds::kRunsOnly ? std::string("RunsOnly")
                                                                          : std::string("DatabaseAndRuns");
                         });

// The worker's side: a run whose disk fills up under it exits with status 4 (not 1, a failed
// run), keeps its last checkpoint, and once there is room resumes to the result of a run that
// never stopped.
TEST_F(CampaignDiskFull, ARunThatFindsTheDiskFullExitsFourAndResumesFromItsCheckpoint) {
  const json config = {{"N", 120},
                       {"seed", 3},
                       {"start", {{"kind", "random"}, {"phi", 0.1}}},
                       {"contact", {{"mu_s", 0.3}}},
                       {"protocol", {{"kind", "stress"}, {"pressure", 1e-4}, {"stress_ratio", 0.8}}},
                       {"duration_tc", 2000},
                       {"sample_every", 100},
                       {"checkpoint_every", 2000}};
  testing::write_text(dir_ / "run.json", config.dump());
  const auto reference = testing::run_shell(
      testing::flowarrest_command({"run", (dir_ / "run.json").string(), "--out", (dir_ / "reference").string(), "--quiet"}),
      dir_);
  ASSERT_EQ(reference.status, 0) << reference.err;

  const fs::path out = disk_ / "out";
  {
    testing::ChildProcess run(FLOWARREST_BINARY, {"run", (dir_ / "run.json").string(), "--out", out.string(), "--quiet"},
                              dir_ / "run.out", dir_ / "run.err");
    ASSERT_TRUE(testing::wait_until([&] { return fs::exists(disk_ / "out.partial" / "checkpoint.bin") || run.exited(); }));
    fill_the_disk();
    EXPECT_EQ(run.wait(), 4) << testing::read_text(dir_ / "run.err");
  }
  const auto err = lines_of(testing::read_text(dir_ / "run.err"));
  ASSERT_FALSE(err.empty());
  EXPECT_EQ(err.back().rfind("error: out of disk space: " + disk_.string(), 0), 0u) << err.back();
  EXPECT_FALSE(fs::exists(out)) << "no result that looks complete";
  ASSERT_TRUE(fs::exists(disk_ / "out.partial" / "checkpoint.bin")) << "the checkpoint is kept";

  fs::remove(disk_ / "filler");
  const auto resumed = testing::run_shell(testing::flowarrest_command({"run", "--resume", out.string(), "--quiet"}), dir_);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(testing::read_text(out / "timeseries.csv"), testing::read_text(dir_ / "reference" / "timeseries.csv"));
  EXPECT_EQ(testing::without_machine_figures(testing::read_text(out / "summary.json")),
            testing::without_machine_figures(testing::read_text(dir_ / "reference" / "summary.json")));
}

}  // namespace
}  // namespace flowarrest
