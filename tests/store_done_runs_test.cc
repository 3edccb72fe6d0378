// Store::done_runs: the runs the estimators fit, in boundary order, with how long each ran.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "db/store.h"
#include "tests/test_support.h"

namespace flowarrest::db {
namespace {

std::string scratch_file(const std::string& test) {
  return (flowarrest::testing::scratch_dir("store_done_runs_" + test) / "results.sqlite").string();
}

// A planned run and what becomes of it.
struct Fate {
  PlannedRun run;
  RunStatus status = RunStatus::kQueued;
  ResultRecord result;  // when done
  double duration_tc = 0;
};

// The time step and collision time a result's summary gives, and the duration they make.
struct Timing {
  double dt, collision_time;
  double duration_tc(std::int64_t steps) const { return static_cast<double>(steps) * dt / collision_time; }
};

Timing timing_of(std::int64_t k) { return {0.01 * static_cast<double>(1 + k % 3), 0.5 + 0.25 * static_cast<double>(k % 2)}; }

// Printed exactly (17 significant digits), as the engine's JSON does.
std::string summary_with(double dt, double collision_time) {
  char text[160];
  std::snprintf(text, sizeof text, R"({"collision_time": %.17g, "dt": %.17g, "outcome": "any"})", collision_time, dt);
  return text;
}

ResultRecord result_for(const RunCoordinates& at, const std::string& outcome, std::int64_t k) {
  ResultRecord r;
  r.outcome = outcome;
  if (outcome == "arrest") r.t_arrest_tc = 100.0 + static_cast<double>(k);
  for (std::size_t i = 0; i < kMeasuredNames.size(); ++i) {
    r.measured.push_back({at.stress_ratio + 0.01 * static_cast<double>(i) + 1e-6 * static_cast<double>(k),
                          1e-3 * static_cast<double>(i + 1)});
  }
  r.strain = 1.0;
  r.steps = 1000 + 7 * k;
  r.wall_seconds = 1.0;
  r.summary_json = summary_with(timing_of(k).dt, timing_of(k).collision_time);
  return r;
}

// 3 mu_s x 2 p_a x 2 N x 5 stress ratios x 5 seeds = 300 runs in every status, done ones with
// every outcome, in a shuffled order so that ids do not follow the boundary order.
std::vector<Fate> campaign_fates() {
  static const std::vector<std::string> outcomes = {"arrest", "flow", "undecided", "failed"};
  std::vector<Fate> fates;
  std::int64_t k = 0;
  for (double mu_s : {0.5, 0.0, 0.3}) {
    for (double pressure : {1e-3, 1e-4}) {
      for (std::int64_t n : {2000, 500}) {
        for (double ratio : {0.4, 0.0, 0.2, 0.6, 0.1}) {
          for (std::int64_t seed : {3, 1, 5, 2, 4}) {
            Fate f;
            f.run.at = {mu_s, ratio, pressure, n, seed};
            f.run.hash = "run" + std::to_string(k);
            f.run.spec_json = "{}";
            const std::int64_t kind = k % 10;
            f.status = kind < 7 ? RunStatus::kDone : kind == 7 ? RunStatus::kQueued
                                                 : kind == 8 ? RunStatus::kRunning
                                                             : RunStatus::kFailed;
            if (f.status == RunStatus::kDone) f.result = result_for(f.run.at, outcomes[static_cast<std::size_t>(k % 4)], k);
            f.duration_tc = timing_of(k).duration_tc(f.result.steps);
            fates.push_back(f);
            ++k;
          }
        }
      }
    }
  }
  std::shuffle(fates.begin(), fates.end(), std::mt19937(2024));
  return fates;
}

void record(Store& store, std::int64_t campaign, const std::vector<Fate>& fates) {
  std::vector<PlannedRun> planned;
  for (const Fate& f : fates) planned.push_back(f.run);
  const auto ids = store.add_runs(campaign, planned);
  for (std::size_t k = 0; k < fates.size(); ++k) {
    const std::int64_t id = ids[k].first;
    switch (fates[k].status) {
      case RunStatus::kDone:
        store.mark_running(id, "host", 1);
        store.mark_done(id, fates[k].result, {});
        break;
      case RunStatus::kRunning: store.mark_running(id, "host", 1); break;
      case RunStatus::kFailed:
        store.mark_running(id, "host", 1);
        store.mark_failed(id, "crashed");
        break;
      default: break;
    }
  }
}

auto boundary_order(const RunCoordinates& a) { return std::tie(a.mu_s, a.pressure, a.n, a.stress_ratio, a.seed); }

TEST(StoreDoneRuns, AreTheDoneRunsThatDidNotFailInBoundaryOrderWithTheirDurations) {
  Store store = Store::open(scratch_file("order"));
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  const auto other = store.create_or_get_campaign("other", "{}");
  const std::vector<Fate> fates = campaign_fates();
  record(store, campaign, fates);
  ResultRecord elsewhere = result_for({0.3, 0.3, 1e-4, 500, 9}, "arrest", 0);
  const auto other_run = store.add_run(other, "elsewhere", "{}", {0.3, 0.3, 1e-4, 500, 9}).first;
  store.mark_running(other_run, "host", 1);
  store.mark_done(other_run, elsewhere, {});

  std::vector<const Fate*> expected;
  for (const Fate& f : fates) {
    if (f.status == RunStatus::kDone && f.result.outcome != "failed") expected.push_back(&f);
  }
  std::sort(expected.begin(), expected.end(),
            [](const Fate* a, const Fate* b) { return boundary_order(a->run.at) < boundary_order(b->run.at); });

  const std::vector<BoundaryRunRecord> runs = store.done_runs(campaign);
  ASSERT_EQ(runs.size(), expected.size()) << "done runs only, failed outcomes and the other campaign's left out";
  ASSERT_GT(runs.size(), 100u);
  bool undecided_kept = false;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const BoundaryRunRecord& got = runs[k];
    const Fate& want = *expected[k];
    ASSERT_EQ(boundary_order(got.at), boundary_order(want.run.at)) << "run " << k << " out of order";
    EXPECT_EQ(got.outcome, want.result.outcome);
    EXPECT_EQ(got.t_arrest_tc, want.result.t_arrest_tc);
    EXPECT_DOUBLE_EQ(got.duration_tc, want.duration_tc) << want.run.hash;
    ASSERT_EQ(got.measured.size(), kMeasuredNames.size());
    for (std::size_t i = 0; i < kMeasuredNames.size(); ++i) {
      EXPECT_EQ(got.measured[i].mean, want.result.measured[i].mean);
      EXPECT_EQ(got.measured[i].error, want.result.measured[i].error);
    }
    undecided_kept = undecided_kept || got.outcome == "undecided";
  }
  EXPECT_TRUE(undecided_kept);
  ASSERT_EQ(store.done_runs(other).size(), 1u);
  EXPECT_EQ(store.done_runs(other)[0].at.seed, 9);
  EXPECT_TRUE(store.done_runs(12345).empty()) << "no such campaign";
}

TEST(StoreDoneRuns, ADurationFollowsTheResultStoredLastAndIsNaNWithoutTheSummarysTimes) {
  Store store = Store::open(scratch_file("duration"));
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  const RunCoordinates at{0.3, 0.2, 1e-4, 500, 1};
  const auto id = store.add_run(campaign, "a", "{}", at).first;
  store.mark_running(id, "host", 1);
  ResultRecord first = result_for(at, "flow", 0);
  store.mark_done(id, first, {});
  ResultRecord again = result_for(at, "flow", 4);
  store.mark_done(id, again, {});
  ASSERT_EQ(store.done_runs(campaign).size(), 1u);
  EXPECT_DOUBLE_EQ(store.done_runs(campaign)[0].duration_tc, timing_of(4).duration_tc(again.steps))
      << "the result stored again";

  ResultRecord without_times = again;
  without_times.summary_json = R"({"outcome": "flow"})";
  store.mark_done(id, without_times, {});
  EXPECT_TRUE(std::isnan(store.done_runs(campaign)[0].duration_tc));
  without_times.summary_json = "not JSON";
  store.mark_done(id, without_times, {});
  EXPECT_TRUE(std::isnan(store.done_runs(campaign)[0].duration_tc)) << "a summary that is not JSON is stored all the same";
}

}  // namespace
}  // namespace flowarrest::db
