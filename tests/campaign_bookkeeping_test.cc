// The manager's bookkeeping over many boundaries, with no simulation: an executor that finishes
// every run within a few polls, with outcomes that follow a made-up boundary. The manager refines only the
// boundaries whose runs changed since it last looked; a manager that looks at every boundary
// afresh must then find nothing left to do.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "campaign/campaign_config.h"
#include "campaign/campaign_manager.h"
#include "campaign/executor.h"
#include "campaign/refinement.h"
#include "analysis/state_point_groups.h"
#include "db/store.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Arrests below mu_c = 0.1 + mu_s / 2 (seed 3 a little higher, so that some points are mixed).
json synthetic_summary(const json& spec) {
  const double mu_s = spec["contact"]["mu_s"], ratio = spec["protocol"]["stress_ratio"];
  const int seed = spec["seed"];
  const bool arrests = ratio < 0.1 + mu_s / 2 + (seed == 3 ? 0.01 : 0.0);
  json means = json::object();
  for (const std::string& name : db::kMeasuredNames) means[name] = {{"mean", arrests ? 0.6 : ratio}, {"error", 1e-3}};
  return {{"outcome", arrests ? "arrest" : "flow"},
          {"t_arrest_tc", arrests ? json(100.0) : json(nullptr)},
          {"steady_state", {{"means", means}}},
          {"total_strain", 1.0},
          {"steps", 1000},
          {"wall_seconds", 1.0},
          {"collision_time", 1.0}};
}

// Finishes each run at once or after a wait or two (by its id), so that some boundaries still
// have a run going when another's bracket is refined.
class QuickExecutor final : public Executor {
 public:
  QuickExecutor(const fs::path& work_dir, std::size_t slots) : Executor(work_dir), slots_(slots) {}
  std::size_t free_slots() const override { return slots_ - held_.size(); }
  int running() const override { return static_cast<int>(held_.size()); }
  bool adopts(std::int64_t, const std::string&, std::int64_t) const override { return false; }
  std::vector<StartedRun> start(const std::vector<RunTask>& queued) override {
    std::vector<StartedRun> started;
    for (const RunTask& task : queued) {
      if (held_.size() >= slots_) break;
      const fs::path out = run_dir(task.hash) / "out";
      fs::create_directories(out);
      std::ofstream(out / "summary.json") << synthetic_summary(json::parse(task.spec_json)).dump();
      std::ofstream(out / "timeseries.csv") << "time,phi,mu,p,gdot,I,Z\n0,0.6,0.1,1e-4,0,0,4\n";
      held_.push_back({{task.run_id, task.hash, RunCompletion::Kind::kFinished, ""}, static_cast<int>(task.run_id % 3)});
      started.push_back({task.run_id, "test", 0});
      ++started_;
    }
    return started;
  }
  std::vector<RunCompletion> wait(double) override {
    std::vector<RunCompletion> finished;
    std::vector<Held> still;
    for (Held& h : held_) {
      if (h.waits_left-- == 0) {
        finished.push_back(h.completion);
      } else {
        still.push_back(h);
      }
    }
    held_ = std::move(still);
    return finished;
  }
  std::vector<RunCompletion> stop() override {
    std::vector<RunCompletion> all;
    for (const Held& h : std::exchange(held_, {})) all.push_back(h.completion);
    return all;
  }
  long runs_started() const { return started_; }

 private:
  struct Held {
    RunCompletion completion;
    int waits_left;
  };
  std::size_t slots_;
  std::vector<Held> held_;
  long started_ = 0;
};

CampaignConfig many_boundaries() {
  const json config = {
      {"name", "many"},
      {"base", {{"start", {{"kind", "random"}, {"phi", 0.1}}}}},
      {"sweep",
       {{"mu_s", {0.0, 0.2, 0.4, 0.6}}, {"stress_ratio", {0.0, 0.2, 0.4, 0.6}}, {"pressure", {1e-4, 2e-4}},
        {"N", {500, 1000}}, {"seeds", 3}}},
      {"refinement", {{"tolerance", 0.02}, {"seeds", 3}, {"max_points", 4}}}};
  return parse_campaign_config(config.dump(), "many.json");
}

TEST(CampaignBookkeeping, EveryBoundaryIsRefinedToTheEndAndAFreshManagerFindsNothingLeft) {
  const fs::path dir = testing::scratch_dir("campaign_bookkeeping");
  const CampaignConfig config = many_boundaries();
  db::Store store = db::Store::open((dir / "r.sqlite").string());
  const std::int64_t id = plan_campaign(store, config);
  CampaignOptions options;
  options.show_progress = false;
  {
    QuickExecutor executor(dir / "runs", 5);
    const CampaignOutcome outcome = run_campaign_with(executor, store, id, config, options, 0);
    EXPECT_FALSE(outcome.interrupted);
    EXPECT_EQ(outcome.runs_failed, 0);
    EXPECT_GT(outcome.runs_done, 4 * 4 * 2 * 2 * 3) << "the grid and its refined points";
    EXPECT_EQ(outcome.runs_done, executor.runs_started());
  }
  campaign::RefinementSettings settings{config.refinement.tolerance, config.refinement.seeds,
                                        config.refinement.max_points};
  const auto groups = analysis::group_by_boundary(store.state_points(id));
  EXPECT_EQ(groups.size(), 4u * 2u * 2u);
  for (const auto& group : groups) {
    int added = 0;
    for (const db::StatePoint& p : group) {
      if (p.at.stress_ratio != 0.0 && p.at.stress_ratio != 0.2 && p.at.stress_ratio != 0.4 && p.at.stress_ratio != 0.6) {
        ++added;
      }
    }
    EXPECT_GT(added, 0) << "mu_s = " << group.front().at.mu_s << " has a bracket to refine";
    EXPECT_TRUE(campaign::next_stress_ratios(group, settings, added).empty())
        << "mu_s = " << group.front().at.mu_s << ", p_a = " << group.front().at.pressure
        << ", N = " << group.front().at.n << " was left with a point to add";
  }
  const long runs = static_cast<long>(store.runs(id).size());
  QuickExecutor fresh(dir / "runs", 5);
  const CampaignOutcome again = run_campaign_with(fresh, store, id, config, options, 0);
  EXPECT_EQ(fresh.runs_started(), 0) << "a manager that looks at every boundary adds nothing";
  EXPECT_EQ(static_cast<long>(store.runs(id).size()), runs);
  EXPECT_EQ(again.runs_done, runs);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace flowarrest
