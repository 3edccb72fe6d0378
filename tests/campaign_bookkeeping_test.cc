// The manager's bookkeeping over many boundaries, with no simulation: an executor that finishes
// every run within a few polls, with outcomes that follow a made-up boundary. The manager refines only the
// boundaries whose runs changed since it last looked; a manager that looks at every boundary
// afresh must then find nothing left to do.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <algorithm>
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
bool arrests_below_a_step(const json& spec) {
  const double mu_s = spec["contact"]["mu_s"], ratio = spec["protocol"]["stress_ratio"];
  const int seed = spec["seed"];
  return ratio < 0.1 + mu_s / 2 + (seed == 3 ? 0.01 : 0.0);
}

// A transition of width 0.02 about x_c = 0.37: each seed's own threshold, spread over
// x_c +- 0.04 by a hash of the seed, so that seeds disagree near x_c as real ones do.
bool arrests_across_a_width(const json& spec) {
  const double ratio = spec["protocol"]["stress_ratio"];
  const int seed = spec["seed"];
  const double spread = static_cast<double>((seed * 7919) % 9 - 4) / 4;
  return ratio < 0.37 + 0.04 * spread;
}

json synthetic_summary(const json& spec, bool arrests) {
  const double ratio = spec["protocol"]["stress_ratio"];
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
  using Oracle = bool (*)(const json& spec);
  QuickExecutor(const fs::path& work_dir, std::size_t slots, Oracle arrests = arrests_below_a_step)
      : Executor(work_dir), slots_(slots), arrests_(arrests) {}
  std::size_t free_slots() const override { return slots_ - held_.size(); }
  int running() const override { return static_cast<int>(held_.size()); }
  bool adopts(std::int64_t, const std::string&, std::int64_t) const override { return false; }
  std::vector<StartedRun> start(const std::vector<RunTask>& queued) override {
    std::vector<StartedRun> started;
    for (const RunTask& task : queued) {
      if (held_.size() >= slots_) break;
      const fs::path out = run_dir(task.hash) / "out";
      fs::create_directories(out);
      const json spec = json::parse(task.spec_json);
      std::ofstream(out / "summary.json") << synthetic_summary(spec, arrests_(spec)).dump();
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
  Oracle arrests_;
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
  const campaign::RefinementSettings settings{.tolerance = config.refinement.tolerance,
                                              .seeds = config.refinement.seeds,
                                              .max_points = config.refinement.max_points};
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

// The likelihood design on one boundary whose seeds disagree over a width: it adds groups of
// seeds (numbered on where a point holds runs already), records each as its own, and stops at
// its target or its budget; a fresh manager then adds nothing.
TEST(CampaignBookkeeping, TheLikelihoodDesignRecordsItsPointsAndStopsAtItsTarget) {
  const fs::path dir = testing::scratch_dir("campaign_likelihood");
  const json spec = {
      {"name", "likelihood"},
      {"base", {{"start", {{"kind", "random"}, {"phi", 0.1}}}}},
      {"sweep", {{"mu_s", {0.3}}, {"stress_ratio", {0.0, 0.1, 0.2, 0.3, 0.4, 0.6}}, {"N", {500}}, {"seeds", 3}}},
      {"refinement", {{"design", "likelihood"}, {"tolerance", 0.02}, {"seeds", 3}, {"max_points", 10}}}};
  const CampaignConfig config = parse_campaign_config(spec.dump(), "likelihood.json");
  db::Store store = db::Store::open((dir / "r.sqlite").string());
  const std::int64_t id = plan_campaign(store, config);
  CampaignOptions options;
  options.show_progress = false;
  QuickExecutor executor(dir / "runs", 4, arrests_across_a_width);
  run_campaign_with(executor, store, id, config, options, 0);

  const auto points = store.refinement_points(id);
  ASSERT_FALSE(points.empty());
  EXPECT_LE(points.size(), 10u);
  std::map<double, int> seeds_at;  // the grid's 3, then each group's in turn
  for (double x : config.sweep.stress_ratio) seeds_at[x] = 3;
  std::vector<db::RefinementPoint> in_order = points;
  std::sort(in_order.begin(), in_order.end(), [](const auto& a, const auto& b) { return a.ordinal < b.ordinal; });
  for (std::size_t k = 0; k < in_order.size(); ++k) EXPECT_EQ(in_order[k].ordinal, static_cast<int>(k));
  for (const db::RefinementPoint& p : in_order) {
    EXPECT_EQ(p.design, "likelihood");
    EXPECT_EQ(p.seeds, 3);
    EXPECT_NE(p.reason.find("95% interval on x_c"), std::string::npos) << p.reason;
    EXPECT_EQ(p.at.seed, seeds_at[p.at.stress_ratio] + 1) << "seeds numbered on at " << p.at.stress_ratio;
    seeds_at[p.at.stress_ratio] += p.seeds;
  }
  const auto runs = store.runs(id);
  std::size_t planned = 0;
  for (const auto& [x, seeds] : seeds_at) planned += seeds;
  EXPECT_EQ(runs.size(), planned) << "every group's runs, none twice";

  const auto values = store.critical_values(id);
  const auto x_c = std::find_if(values.begin(), values.end(), [](const db::CriticalValueRecord& v) {
    return v.method == "outcome_model" && v.name == "x_c";
  });
  ASSERT_NE(x_c, values.end());
  ASSERT_TRUE(x_c->low95 && x_c->high95);
  const bool reached = (*x_c->high95 - *x_c->low95) / 2 <= 0.02;
  EXPECT_TRUE(reached || points.size() == 10u) << "stopped short of both its target and its budget";
  EXPECT_TRUE(x_c->value && *x_c->low95 < 0.37 + 0.04 && *x_c->high95 > 0.37 - 0.04) << "near the truth";

  QuickExecutor fresh(dir / "runs", 4, arrests_across_a_width);
  run_campaign_with(fresh, store, id, config, options, 0);
  EXPECT_EQ(fresh.runs_started(), 0) << "a fresh manager finds nothing left to add";
  EXPECT_EQ(store.refinement_points(id).size(), points.size());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace flowarrest
