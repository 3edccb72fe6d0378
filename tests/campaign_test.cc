// Campaigns end to end: run identity and deduplication, bad configs, and the process pool
// surviving a killed worker and a killed manager.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "campaign/campaign_config.h"
#include "campaign/campaign_manager.h"
#include "campaign/local_executor.h"
#include "campaign/run_identity.h"
#include "db/store.h"
#include "engine/run_config.h"
#include "reports/reference_values.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Two state points at mu_s = 0.3, two seeds each: one arrests quickly, one flows.
json tiny_campaign(const std::string& name, std::vector<double> ratios = {0.1, 0.8}) {
  return {{"name", name},
          {"base", {{"start", {{"kind", "random"}, {"phi", 0.1}}}, {"sample_every", 200}}},
          {"sweep", {{"mu_s", {0.3}}, {"stress_ratio", ratios}, {"pressure", {1e-4}}, {"N", {120}}, {"seeds", 2}}},
          {"duration_tc", 800},
          {"refinement", {{"max_points", 0}}},
          {"executor", {{"workers", 2}}}};
}

TEST(RunIdentity, CanonicalAndStable) {
  const json a = json::parse(R"({"N": 100, "seed": 2, "protocol": {"kind": "stress", "stress_ratio": 0.2}})");
  const json b = json::parse(R"({"protocol": {"stress_ratio": 0.2, "kind": "stress"}, "seed": 2, "N": 100,
                                 "contact": {"mu_s": 0.3}, "checkpoint_every_seconds": 5})");
  EXPECT_EQ(run_hash(a, "a"), run_hash(b, "b")) << "key order, explicit defaults and checkpoint cadence do not matter";
  json c = a;
  c["seed"] = 3;
  EXPECT_NE(run_hash(a, "a"), run_hash(c, "c"));
  json d = a;
  d["protocol"]["stress_ratio"] = 0.2000001;
  EXPECT_NE(run_hash(a, "a"), run_hash(d, "d"));
  EXPECT_EQ(run_hash(a, "a").size(), 16u);
}

TEST(CampaignPlan, RelaunchAndExtensionReuseRuns) {
  const fs::path dir = testing::scratch_dir("campaign_plan");
  db::Store store = db::Store::open((dir / "r.sqlite").string());
  const auto first = parse_campaign_config(tiny_campaign("c").dump(), "c.json");
  const std::int64_t id = plan_campaign(store, first);
  EXPECT_EQ(store.runs(id).size(), 4u);
  plan_campaign(store, first);
  EXPECT_EQ(store.runs(id).size(), 4u) << "relaunching adds nothing";
  const auto extended = parse_campaign_config(tiny_campaign("c", {0.1, 0.4, 0.8}).dump(), "c.json");
  plan_campaign(store, extended);
  EXPECT_EQ(store.runs(id).size(), 6u) << "an extended sweep adds only the new state point";
  // Another campaign with an overlapping sweep shares the runs it has in common.
  const auto other = parse_campaign_config(tiny_campaign("other", {0.4}).dump(), "o.json");
  const std::int64_t other_id = plan_campaign(store, other);
  EXPECT_EQ(store.runs(other_id).size(), 2u);
  const auto table = db::Store::open((dir / "r.sqlite").string(), db::Store::Mode::kReadOnly)
                         .query("SELECT count(*) FROM runs");
  EXPECT_EQ(table.rows.at(0).at(0), "6");
  fs::remove_all(dir);
}

// A second campaign over the same sweep finds every run of the first one's refinement already
// done: it must still refine as far as the first did, point after point, and run nothing.
TEST(CampaignPlan, RefinementGoesOnThroughRunsAnotherCampaignDid) {
  const fs::path dir = testing::scratch_dir("campaign_shared_refinement");
  json config = tiny_campaign("first");
  config["duration_tc"] = 3000;
  config["refinement"] = {{"max_points", 2}, {"seeds", 1}};
  testing::write_text(dir / "first.json", config.dump());
  config["name"] = "second";
  testing::write_text(dir / "second.json", config.dump());
  const std::string db_path = (dir / "r.sqlite").string();
  for (const char* name : {"first", "second"}) {
    const auto r = testing::run_shell(
        testing::flowarrest_command({"campaign", "launch", (dir / (std::string(name) + ".json")).string(), "--db",
                                     db_path, "--quiet"}),
        dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  db::Store store = db::Store::open(db_path, db::Store::Mode::kReadOnly);
  const auto points_of = [&](const char* name) { return store.state_points(*store.find_campaign(name)).size(); };
  EXPECT_EQ(points_of("first"), 2u + 2u) << "the grid and two refined points";
  EXPECT_EQ(points_of("second"), points_of("first"));
  EXPECT_EQ(store.query("SELECT count(*) FROM runs").rows.at(0).at(0), "6") << "the second campaign ran nothing";
  fs::remove_all(dir);
}

// The real pool, except that the first mu_s = 0.5 run to end is kept "running" for a while:
// a manager that refines each boundary as soon as its own runs are done starts the
// mu_s = 0.3 boundary's next point meanwhile. Once nothing else can happen (the pool idle for a few
// polls) the held run is let go, so that a manager that waits for every run still finishes.
class HoldingExecutor final : public Executor {
 public:
  HoldingExecutor(const fs::path& work_dir, const std::string& program)
      : Executor(work_dir), pool_(work_dir, program, 2) {}

  std::size_t free_slots() const override {
    const std::size_t free = pool_.free_slots();  // the held run's slot is free in the pool
    return held_ && free > 0 ? free - 1 : free;
  }
  int running() const override { return pool_.running() + (held_ ? 1 : 0); }
  std::vector<StartedRun> start(const std::vector<RunTask>& queued) override {
    idle_polls_ = 0;
    for (const RunTask& t : queued) {
      const json spec = json::parse(t.spec_json);
      const double ratio = spec["protocol"]["stress_ratio"];
      if (spec["contact"]["mu_s"] == 0.3 && ratio != 0.1 && ratio != 0.8 && !held_group_.empty()) {
        refined_while_the_other_boundary_ran = true;
      }
      if (spec["contact"]["mu_s"] == 0.5) held_group_.insert(t.hash);
    }
    return pool_.start(queued);
  }
  std::vector<RunCompletion> wait(double timeout_seconds) override {
    std::vector<RunCompletion> out;
    for (RunCompletion& c : pool_.wait(timeout_seconds)) {
      if (!held_ && !held_once_ && held_group_.count(c.hash)) {
        held_ = c;
        held_once_ = true;
      } else {
        out.push_back(c);
      }
    }
    if (held_ && out.empty() && pool_.running() == 0 && ++idle_polls_ > 3) {
      out.push_back(*held_);
      held_.reset();
    }
    for (const RunCompletion& c : out) held_group_.erase(c.hash);
    return out;
  }
  std::vector<RunCompletion> stop() override { return pool_.stop(); }
  bool adopts(std::int64_t, const std::string&, std::int64_t) const override { return false; }

  bool refined_while_the_other_boundary_ran = false;

 private:
  LocalExecutor pool_;
  std::optional<RunCompletion> held_;
  bool held_once_ = false;
  int idle_polls_ = 0;
  std::set<std::string> held_group_;  // mu_s = 0.5 runs started and not yet reported
};

TEST(CampaignManager, RefinesEachBoundaryOnceItsOwnRunsAreDone) {
  const fs::path dir = testing::scratch_dir("campaign_refines_each_boundary");
  json config = tiny_campaign("two");
  config["sweep"]["mu_s"] = {0.3, 0.5};
  config["duration_tc"] = 3000;  // long enough for 0.1 to arrest
  config["refinement"] = {{"max_points", 1}, {"seeds", 1}};
  const CampaignConfig parsed = parse_campaign_config(config.dump(), "two.json");
  db::Store store = db::Store::open((dir / "r.sqlite").string());
  const std::int64_t id = plan_campaign(store, parsed);
  HoldingExecutor executor(dir / "runs", FLOWARREST_BINARY);
  CampaignOptions options;
  options.show_progress = false;
  const CampaignOutcome outcome = run_campaign_with(executor, store, id, parsed, options, 0.05);
  EXPECT_EQ(outcome.runs_done, 8 + 2) << "the grid and one refined point a boundary";
  EXPECT_EQ(outcome.runs_failed, 0);
  EXPECT_TRUE(executor.refined_while_the_other_boundary_ran);
  fs::remove_all(dir);
}

// A campaign of paths: its runs start from the flows of `parents` at 0.5, not from a gas.
void of_paths(json& c, const std::string& parents) {
  c["parents"] = {{"campaign", parents}, {"stress_ratio", 0.5}, {"outcome", "flow"}};
  c["base"].erase("start");
}

struct BadCampaign {
  const char* name;
  std::function<void(json&)> damage;
  const char* field;
};

TEST(CampaignConfig, BadConfigsNameTheField) {
  const BadCampaign cases[] = {
      {"unknown field", [](json& c) { c["sweeps"] = 1; }, "sweeps"},
      {"no name", [](json& c) { c.erase("name"); }, "name"},
      {"negative mu_s", [](json& c) { c["sweep"]["mu_s"] = {-0.1}; }, "sweep.mu_s"},
      {"empty ratios", [](json& c) { c["sweep"]["stress_ratio"] = json::array(); }, "sweep.stress_ratio"},
      // A reversal needs a sheared parent, and refinement takes flow above the boundary.
      {"negative ratio from the gas", [](json& c) { c["sweep"]["stress_ratio"] = {0.1, -0.2}; }, "sweep.stress_ratio"},
      {"reversal refined", [](json& c) {
         of_paths(c, "prep");
         c["sweep"]["stress_ratio"] = {-0.2};
         c["refinement"]["max_points"] = 2;
       }, "refinement.max_points"},
      {"parents of its own", [](json& c) { of_paths(c, "bad"); }, "parents.campaign"},
      {"reversal beyond -10", [](json& c) {
         of_paths(c, "prep");
         c["sweep"]["stress_ratio"] = {-20};
         c["refinement"]["max_points"] = 0;
       }, "sweep.stress_ratio"},
      {"N in base", [](json& c) { c["base"]["N"] = 10; }, "base.N"},
      {"mu_s in base", [](json& c) { c["base"]["contact"] = {{"mu_s", 0.1}}; }, "base.contact.mu_s"},
      {"nve protocol", [](json& c) { c["base"]["protocol"] = {{"kind", "nve"}}; }, "base.protocol.kind"},
      {"bad base field", [](json& c) { c["base"]["skin"] = -1; }, "base.skin"},
      {"zero duration", [](json& c) { c["duration_tc"] = 0; }, "duration_tc"},
      {"bad tolerance", [](json& c) { c["refinement"]["tolerance"] = 0; }, "refinement.tolerance"},
      {"bad workers", [](json& c) { c["executor"]["workers"] = -2; }, "executor.workers"},
      {"unknown design", [](json& c) { c["refinement"]["design"] = "neyer"; }, "refinement.design"},
      {"design not a string", [](json& c) { c["refinement"]["design"] = 1; }, "refinement.design"},
      // A kind of the wrong JSON type once escaped as the JSON library's own exception.
      {"numeric start kind", [](json& c) { c["base"]["start"] = {{"kind", 3}}; }, "base.start.kind"},
      {"null start kind", [](json& c) { c["base"]["start"] = {{"kind", nullptr}}; }, "base.start.kind"},
      {"numeric protocol kind", [](json& c) { c["base"]["protocol"] = {{"kind", 3}}; }, "base.protocol.kind"},
      {"null protocol kind", [](json& c) { c["base"]["protocol"] = {{"kind", nullptr}}; }, "base.protocol.kind"},
      {"contact not an object", [](json& c) { c["base"]["contact"] = 1; }, "base.contact"},
      {"protocol not an object", [](json& c) { c["base"]["protocol"] = "stress"; }, "base.protocol"},
      // A swept value is named as the sweep's field, and every one of them is checked.
      {"huge later stress ratio", [](json& c) { c["sweep"]["stress_ratio"] = {0.1, 1e308}; }, "sweep.stress_ratio"},
      {"huge later mu_s", [](json& c) { c["sweep"]["mu_s"] = {0.1, 1e6}; }, "sweep.mu_s"},
      {"tiny later pressure", [](json& c) { c["sweep"]["pressure"] = {1e-4, 1e-12}; }, "sweep.pressure"},
      {"huge later N", [](json& c) { c["sweep"]["N"] = {100, 1000000000}; }, "sweep.N"},
      {"shear stress of the largest ratio and pressure", [](json& c) {
         c["sweep"]["stress_ratio"] = {0.1, 5};
         c["sweep"]["pressure"] = {1e-4, 0.5};
       }, "sweep.stress_ratio"},
      {"too long", [](json& c) { c["duration_tc"] = 1e300; }, "duration_tc"},
      {"seeds beyond int", [](json& c) { c["sweep"]["seeds"] = 4294967297LL; }, "sweep.seeds"},
      {"too many runs", [](json& c) {
         c["sweep"]["seeds"] = 10000;
         c["sweep"]["stress_ratio"] = json::array();
         for (int i = 0; i < 200; ++i) c["sweep"]["stress_ratio"].push_back(0.001 * i);
       }, "sweep"},
      {"max_points beyond int", [](json& c) { c["refinement"]["max_points"] = 4294967297LL; }, "refinement.max_points"},
      {"workers beyond int", [](json& c) { c["executor"]["workers"] = 4294967297LL; }, "executor.workers"},
  };
  for (const BadCampaign& b : cases) {
    json c = tiny_campaign("bad");
    b.damage(c);
    try {
      parse_campaign_config(c.dump(), "bad.json");
      ADD_FAILURE() << b.name << ": accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), b.field) << b.name << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      EXPECT_EQ(std::string(e.what()).rfind("bad.json: ", 0), 0u) << e.what();
    }
  }
}

TEST(CampaignConfig, ACampaignOfPathsMayReverseTheShear) {
  json c = tiny_campaign("reversal", {-0.5, -0.2});
  of_paths(c, "prep");
  const CampaignConfig parsed = parse_campaign_config(c.dump(), "reversal.json");
  EXPECT_EQ(parsed.sweep.stress_ratio, (std::vector<double>{-0.5, -0.2}));
}

TEST(CampaignConfig, TheLikelihoodDesignTakesItsOwnDefaultTargetAndRoundTrips) {
  json c = tiny_campaign("d");
  c["refinement"] = {{"design", "likelihood"}};
  const CampaignConfig likelihood = parse_campaign_config(c.dump(), "d.json");
  EXPECT_EQ(likelihood.refinement.design, "likelihood");
  EXPECT_EQ(likelihood.refinement.tolerance, 0.01) << "a 95% half-width on x_c";
  const CampaignConfig again = parse_campaign_config(to_json(likelihood).dump(), "again.json");
  EXPECT_EQ(again.refinement.design, "likelihood");
  EXPECT_EQ(again.refinement.tolerance, 0.01);
  c["refinement"] = json::object();
  const CampaignConfig bisection = parse_campaign_config(c.dump(), "d.json");
  EXPECT_EQ(bisection.refinement.design, "bisection");
  EXPECT_EQ(bisection.refinement.tolerance, 0.02) << "the bracket's width";
}

// The real program, killed in the middle.
class CampaignProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir(std::string("campaign_process_") +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
    testing::write_text(dir_ / "c.json", tiny_campaign("kill").dump());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string db() const { return (dir_ / "r.sqlite").string(); }
  std::string launch() const {
    return testing::flowarrest_command({"campaign", "launch", (dir_ / "c.json").string(), "--db", db(), "--quiet"});
  }
  // Matches a worker's command line but not this test's shell, whose line also holds the
  // words; pgrep -P keeps to this manager's workers (ctest runs other campaigns at once).
  static constexpr const char* kWorker = "'^[^ ]*flowarrest run spec[.]json'";
  // Shell snippet: wait until `condition` holds (up to 60 s).
  static std::string wait_for(const std::string& condition) {
    return "for i in $(seq 1 3000); do " + condition + " && break; sleep 0.02; done; ";
  }
  void expect_every_run_done_once() const {
    db::Store store = db::Store::open(db(), db::Store::Mode::kReadOnly);
    const auto id = store.find_campaign("kill");
    ASSERT_TRUE(id);
    const auto runs = store.runs(*id);
    ASSERT_EQ(runs.size(), 4u);
    for (const auto& r : runs) {
      EXPECT_EQ(r.status, db::RunStatus::kDone) << r.hash << ": " << r.error;
      EXPECT_TRUE(store.result(r.id).has_value());
    }
    EXPECT_EQ(store.query("SELECT count(*) FROM results").rows.at(0).at(0), "4");
    EXPECT_TRUE(store.integrity_ok());
  }
  fs::path dir_;
};

TEST_F(CampaignProcess, AKilledWorkerIsRecordedAndRetried) {
  // Kill -9 the first worker that starts; the manager records why and runs it again.
  const auto r = testing::run_shell(
      launch() + " & manager=$!; " +
          wait_for(std::string("pid=$(pgrep -P $manager -f -n ") + kWorker + "); [ -n \"$pid\" ]") +
          "kill -9 $pid; wait $manager",
      dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  expect_every_run_done_once();
  db::Store store = db::Store::open(db(), db::Store::Mode::kReadOnly);
  const auto retried = store.query("SELECT count(*) FROM runs WHERE attempts = 2 AND error LIKE '%signal 9%'");
  EXPECT_EQ(retried.rows.at(0).at(0), "1") << "the killed run was retried once, with the reason kept";
}

TEST_F(CampaignProcess, AManagerKilledMidCampaignResumesWithoutLossOrDuplicates) {
  const auto r = testing::run_shell(
      launch() + " & manager=$!; " + wait_for(std::string("pgrep -P $manager -f ") + kWorker + " >/dev/null") +
          "sleep 0.3; kill -9 $manager; wait $manager; " +
          // Orphaned workers got SIGTERM (death signal) and checkpoint; resume waits for their locks.
          testing::flowarrest_command({"campaign", "resume", "--db", db(), "--quiet"}),
      dir_);
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  expect_every_run_done_once();
}

// Ctrl-C on a terminal sends SIGINT to the manager's whole process group: every worker must
// still get exactly one stop request, write its checkpoint and be requeued, not killed.
TEST_F(CampaignProcess, InterruptingTheManagersProcessGroupCheckpointsEveryWorker) {
  json config = tiny_campaign("kill");
  config["duration_tc"] = 8000;  // runs of a few seconds: still running when interrupted
  testing::write_text(dir_ / "c.json", config.dump());
  const auto r = testing::run_shell(
      // The manager leads a process group of its own, as a terminal's foreground job does.
      "pidfile=" + testing::shell_quote((dir_ / "manager.pid").string()) + "; " +
          "setsid -w sh -c " + testing::shell_quote("echo $$ > \"$0\"; exec " + launch()) + " \"$pidfile\" & waiter=$!; " +
          wait_for("[ -s \"$pidfile\" ]") + "manager=$(cat \"$pidfile\"); " +
          wait_for(std::string("[ $(pgrep -P $manager -f ") + kWorker + " | wc -l) = 2 ]") +
          "sleep 0.5; kill -INT -$manager; wait $waiter; echo \"manager exit $?\"",
      dir_);
  EXPECT_NE(r.out.find("manager exit 3"), std::string::npos) << r.out << r.err;
  {
    db::Store store = db::Store::open(db(), db::Store::Mode::kReadOnly);
    // The running workers were stopped (checkpointed, or stopped while still starting).
    const auto stopped = store.query("SELECT count(*) FROM runs WHERE status = 'queued' AND error LIKE 'interrupted:%'");
    EXPECT_NE(stopped.rows.at(0).at(0), "0") << "a running worker was stopped cleanly";
    const auto checkpointed = store.query("SELECT count(*) FROM runs WHERE error LIKE 'interrupted: checkpoint written%'");
    EXPECT_NE(checkpointed.rows.at(0).at(0), "0") << "a run under way wrote its checkpoint instead of dying";
    EXPECT_EQ(store.query("SELECT count(*) FROM runs WHERE attempts > 0 AND status = 'queued'").rows.at(0).at(0), "0")
        << "a stopped run keeps its attempts";
    EXPECT_EQ(store.query("SELECT count(*) FROM runs WHERE error LIKE '%signal%'").rows.at(0).at(0), "0");
  }
  const auto resumed = testing::run_shell(testing::flowarrest_command({"campaign", "resume", "--db", db(), "--quiet"}), dir_);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  expect_every_run_done_once();
}

TEST_F(CampaignProcess, BadDatabasesAndNamesAreRefused) {
  testing::write_text(dir_ / "not.sqlite", "this is not a database");
  auto r = testing::run_shell(
      testing::flowarrest_command({"campaign", "launch", (dir_ / "c.json").string(), "--db", (dir_ / "not.sqlite").string()}),
      dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not.sqlite"), std::string::npos) << r.err;
  EXPECT_EQ(testing::read_text(dir_ / "not.sqlite"), "this is not a database") << "left untouched";
  r = testing::run_shell(testing::flowarrest_command({"campaign", "status", "--db", db()}), dir_);
  EXPECT_EQ(r.status, 2) << "a missing database is not created by status";
  EXPECT_FALSE(fs::exists(db()));
  db::Store::open(db());
  r = testing::run_shell(testing::flowarrest_command({"campaign", "resume", "--db", db(), "--campaign", "nope"}), dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no campaign named 'nope'"), std::string::npos) << r.err;
  r = testing::run_shell(testing::flowarrest_command({"query", "--db", db(), "--sql", "DELETE FROM runs"}), dir_);
  EXPECT_EQ(r.status, 2) << "query opens the database read-only";
}

}  // namespace
}  // namespace flowarrest

namespace flowarrest {
namespace {

// Every shipped config stays valid as the rules evolve.
TEST(ShippedConfigs, AllParse) {
  int campaigns = 0, runs = 0, references = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(testing::source_path("configs"))) {
    if (!entry.is_regular_file()) continue;
    const std::string path = entry.path().string();
    const nlohmann::json doc = nlohmann::json::parse(testing::read_text(entry.path()));
    if (doc.contains("sweep")) {
      EXPECT_NO_THROW(load_campaign_config(path)) << path;
      ++campaigns;
    } else if (doc.contains("values")) {
      EXPECT_NO_THROW(reports::read_reference_values(path)) << path;
      ++references;
    } else {
      EXPECT_NO_THROW(load_run_config(path)) << path;
      ++runs;
    }
  }
  EXPECT_GE(campaigns, 3 + 5);  // quick, standard, paper, validation..., sensitivity/*
  EXPECT_GE(runs, 4);
  EXPECT_EQ(references, 1);  // paper_values
}

}  // namespace
}  // namespace flowarrest
