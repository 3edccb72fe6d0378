// A real refining campaign under chaos: the manager is killed with SIGKILL at seeded random
// moments across the campaign, some of its workers with it or just before (SIGKILL) or left
// running past it (frozen with SIGSTOP, so that the next manager starts while they hold their
// runs), and it is resumed each time with `campaign resume`. In the end every run is recorded
// once and done, no run was worked on by two workers at once, only the killed workers' runs
// count attempts, and the results and critical values are those of the same campaign run
// without interruption, bit for bit. FLOWARREST_FUZZ_LONG=1 kills more often (40 times), over a
// longer campaign.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "campaign/campaign_config.h"
#include "db/store.h"
#include "tests/campaign_record.h"
#include "tests/cli_support.h"
#include "tests/process_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ChildProcess;

bool long_mode() {
  const char* v = std::getenv("FLOWARREST_FUZZ_LONG");
  return v && std::string(v) == "1";
}

// One boundary, refined: which points the refinement adds follows from the results of the
// points before, so a run recorded wrongly or lost changes the whole campaign after it.
// Runs checkpoint every 1000 steps (of some 75000), so that a killed worker resumes from one.
json chaos_campaign() {
  return {{"name", "chaos"},
          {"base",
           {{"start", {{"kind", "random"}, {"phi", 0.1}}},
            {"protocol", {{"kind", "stress"}, {"cell_dof", "volume+shear"}}},
            {"sample_every", 200},
            {"checkpoint_every", 1000}}},
          {"sweep", {{"mu_s", {0.3}}, {"stress_ratio", {0.1, 0.8}}, {"pressure", {1e-4}}, {"N", {120}}, {"seeds", 2}}},
          {"duration_tc", long_mode() ? 3000 : 1500},
          {"refinement", {{"tolerance", 0.02}, {"seeds", 2}, {"max_points", long_mode() ? 5 : 3}}},
          {"executor", {{"workers", 2}, {"max_attempts", 3}}}};
}

class CampaignChaos : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir("campaign_chaos");
    testing::write_text(dir_ / "chaos.json", chaos_campaign().dump());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> launch(const fs::path& db) const {
    return {"campaign", "launch", (dir_ / "chaos.json").string(), "--db", db.string(), "--quiet"};
  }
  static std::vector<std::string> resume(const fs::path& db) { return {"campaign", "resume", "--db", db.string(), "--quiet"}; }

  fs::path dir_;
};

std::int64_t count_of(const fs::path& db, const std::string& sql) {
  try {
    const db::Store store = db::Store::open(db.string(), db::Store::Mode::kReadOnly);
    return std::stoll(store.query(sql).rows.at(0).at(0));
  } catch (const db::StoreError&) {
    return 0;  // not created yet, or the campaign not recorded yet
  }
}

// The run a worker works on: the hash its run directory is named after, or "" while it is
// still between fork and its chdir there.
std::string run_of(pid_t worker) {
  const fs::path dir = testing::working_directory(worker);
  return dir.parent_path().filename() == "chaos.sqlite.runs" ? dir.filename().string() : "";
}

// Workers stopped with SIGSTOP, let go (SIGCONT) when this goes out of scope: they then get
// the SIGTERM their manager's death sent them, and checkpoint.
class FrozenWorkers {
 public:
  FrozenWorkers() = default;
  FrozenWorkers(const FrozenWorkers&) = delete;
  FrozenWorkers& operator=(const FrozenWorkers&) = delete;
  ~FrozenWorkers() {
    for (const pid_t pid : pids_) kill(pid, SIGCONT);
  }
  void freeze(pid_t pid, const std::string& run) {
    if (kill(pid, SIGSTOP) != 0) return;
    pids_.push_back(pid);
    runs_.push_back(run);
  }
  bool any_alive() const {
    return std::any_of(pids_.begin(), pids_.end(), [](pid_t pid) { return testing::is_alive(pid); });
  }
  // Whether a frozen worker still alive works on `run`. One frozen before it had set its
  // SIGTERM handler is gone: the SIGTERM of its manager's death kills even a stopped process.
  bool holds_run(const std::string& run) const {
    for (std::size_t k = 0; k < pids_.size(); ++k) {
      if (!run.empty() && runs_[k] == run && testing::is_alive(pids_[k])) return true;
    }
    return false;
  }

 private:
  std::vector<pid_t> pids_;
  std::vector<std::string> runs_;  // their runs' hashes
};

// The moments of the kills: fractions of the campaign's runs done, sorted, so that they fall
// across the campaign whatever the machine's speed; below 0.6, so that each comes before the
// end: after the last moment the test still pauses within a run, may wait for a worker and
// watches a frozen one, and on a loaded machine the last two rounds (four of the ten runs)
// must outlast that.
std::vector<double> kill_moments(std::mt19937_64& random, int kills) {
  std::uniform_real_distribution<double> fraction(0.0, 0.6);
  std::vector<double> moments(static_cast<std::size_t>(kills));
  for (double& f : moments) f = fraction(random);
  std::sort(moments.begin(), moments.end());
  return moments;
}

// The campaign under chaos: its manager of the moment, and what was done to it.
class Chaos {
 public:
  Chaos(const fs::path& db, std::vector<std::string> launch, std::vector<std::string> resume, fs::path log)
      : db_(db), resume_(std::move(resume)), log_(std::move(log)),
        manager_(std::make_unique<ChildProcess>(FLOWARREST_BINARY, launch, log_)) {}

  ChildProcess& manager() { return *manager_; }
  std::int64_t count(const std::string& sql) const { return count_of(db_, sql); }
  void pause(double seconds) const { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

  // SIGKILL to one of the manager's workers, at most once a run, so that no run reaches its
  // attempt limit (3) by the test's doing. A manager just resumed may not have one yet.
  void kill_a_worker() {
    const pid_t worker = a_worker();
    if (worker > 0 && kill(worker, SIGKILL) == 0) ++worker_kills_[run_of(worker)];
  }
  // A worker slow to stop (SIGSTOP): it outlives its manager, and the next starts meanwhile.
  void freeze_a_worker(FrozenWorkers& frozen) const {
    const pid_t worker = a_worker();
    if (worker > 0) frozen.freeze(worker, run_of(worker));
  }
  void kill_the_manager_and_resume() {
    manager_->kill_and_wait();
    ++manager_kills_;
    manager_ = std::make_unique<ChildProcess>(FLOWARREST_BINARY, resume_, log_);
  }
  // For `seconds`, whether the new manager leaves the frozen workers' runs alone.
  void watch(const FrozenWorkers& frozen, double seconds) {
    if (!frozen.any_alive()) return;
    ++outlived_;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      for (const pid_t worker : testing::children_of(manager_->pid())) {
        if (frozen.holds_run(run_of(worker))) ++runs_started_twice_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  int manager_kills() const { return manager_kills_; }
  int runs_started_twice() const { return runs_started_twice_; }
  int worker_kills_of(const std::string& run) const {
    return worker_kills_.count(run) ? worker_kills_.at(run) : 0;
  }
  std::string summary() const {
    return "killed the manager " + std::to_string(manager_kills_) + " times and " +
           std::to_string(worker_kills_.size()) + " workers; " + std::to_string(outlived_) +
           " workers outlived their manager";
  }
  bool killed_a_worker() const { return !worker_kills_.empty(); }

 private:
  // One of the manager's workers at work on a run none of the others killed, waiting a little
  // for one; 0 if none comes (the campaign between rounds).
  pid_t a_worker() const {
    pid_t found = 0;
    testing::wait_until(
        [&] {
          for (const pid_t worker : testing::children_of(manager_->pid())) {
            const std::string run = run_of(worker);
            if (!run.empty() && !worker_kills_.count(run)) found = worker;
            if (found) return true;
          }
          return manager_->exited();
        },
        2);
    return found;
  }

  fs::path db_;
  std::vector<std::string> resume_;
  fs::path log_;
  std::unique_ptr<ChildProcess> manager_;
  std::map<std::string, int> worker_kills_;  // by run hash
  int manager_kills_ = 0, outlived_ = 0, runs_started_twice_ = 0;
};

TEST_F(CampaignChaos, KilledManagersAndWorkersChangeNothingInTheResults) {
  const fs::path reference_db = dir_ / "reference.sqlite", chaos_db = dir_ / "chaos.sqlite";
  {
    ChildProcess reference(FLOWARREST_BINARY, launch(reference_db), dir_ / "reference.log");
    ASSERT_EQ(reference.wait(), 0) << testing::read_text(dir_ / "reference.log");
  }
  const testing::CampaignRecord expected = testing::campaign_record(reference_db);
  const auto total_runs = static_cast<std::int64_t>(expected.runs.rows.size());
  const std::int64_t grid_runs = 2 * 2;
  ASSERT_GT(total_runs, grid_runs) << "the campaign refines";
  const double mean_run_seconds = std::stod(db::Store::open(reference_db.string(), db::Store::Mode::kReadOnly)
                                                .query("SELECT avg(wall_seconds) FROM results")
                                                .rows.at(0)
                                                .at(0));

  std::mt19937_64 random(0xC4A05);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int kills = long_mode() ? 40 : 10;
  Chaos chaos(chaos_db, launch(chaos_db), resume(chaos_db), dir_ / "chaos.log");
  // Killed before it has recorded its campaign, a launch is launched again, not resumed.
  ASSERT_TRUE(testing::wait_until([&] { return chaos.count("SELECT count(*) FROM runs") >= grid_runs; }))
      << "the campaign was never planned";
  for (const double moment : kill_moments(random, kills)) {
    const auto done = static_cast<std::int64_t>(moment * static_cast<double>(total_runs));
    ASSERT_TRUE(testing::wait_until([&] {
      return chaos.count("SELECT count(*) FROM runs WHERE status = 'done'") >= done || chaos.manager().exited();
    }));
    chaos.pause(unit(random) * 0.5 * mean_run_seconds);  // somewhere within a run
    if (unit(random) < 0.4) {
      chaos.kill_a_worker();
      chaos.pause(unit(random) * 0.3);  // the manager may or may not hear of it
    }
    FrozenWorkers frozen;
    if (unit(random) < 0.3) chaos.freeze_a_worker(frozen);
    ASSERT_FALSE(chaos.manager().exited()) << "the campaign ended before kill " << chaos.manager_kills() + 1 << " of "
                                           << kills << ":\n" << testing::read_text(dir_ / "chaos.log");
    chaos.kill_the_manager_and_resume();
    chaos.watch(frozen, 0.2 + unit(random) * 0.8);
  }
  ASSERT_EQ(chaos.manager().wait(), 0) << testing::read_text(dir_ / "chaos.log");
  std::cout << chaos.summary() << "\n";
  EXPECT_GE(chaos.manager_kills(), 10);
  EXPECT_TRUE(chaos.killed_a_worker()) << "the seed chose no worker to kill";
  EXPECT_EQ(chaos.runs_started_twice(), 0) << "a run was started while a worker of an earlier manager still held it";

  testing::expect_same_record(testing::campaign_record(chaos_db), expected);
  const db::Store store = db::Store::open(chaos_db.string(), db::Store::Mode::kReadOnly);
  EXPECT_TRUE(store.integrity_ok());
  EXPECT_EQ(store.query("SELECT count(DISTINCT hash) FROM runs").rows.at(0).at(0), std::to_string(total_runs));
  // Only crashes count as attempts: a manager's death is not the run's failure.
  for (const auto& row : store.query("SELECT hash, attempts FROM runs").rows) {
    const int killed = chaos.worker_kills_of(row[0]);
    EXPECT_LE(std::stoi(row[1]), 1 + killed) << "run " << row[0] << " was killed " << killed << " times";
  }
}

// The one moment the schedule above leaves out, as a launch killed there leaves it: the
// campaign recorded, its initial grid not yet. Resume plans what is missing and runs it.
TEST_F(CampaignChaos, ALaunchKilledWhilePlanningIsResumedWithItsWholeGrid) {
  json config = chaos_campaign();
  config["duration_tc"] = 100;
  config["refinement"] = {{"max_points", 0}};
  const CampaignConfig parsed = parse_campaign_config(config.dump(), "chaos.json");
  const fs::path db = dir_ / "planning.sqlite";
  db::Store::open(db.string()).create_or_get_campaign(parsed.name, to_json(parsed).dump());
  const auto r = testing::run_shell(testing::flowarrest_command({"campaign", "resume", "--db", db.string(), "--quiet"}), dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const db::Store store = db::Store::open(db.string(), db::Store::Mode::kReadOnly);
  EXPECT_EQ(store.counts(*store.find_campaign("chaos")).done, 2 * 2) << "every run of the grid";
}

}  // namespace
}  // namespace flowarrest
