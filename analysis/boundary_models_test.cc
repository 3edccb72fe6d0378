#include "analysis/boundary_models.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace flowarrest::analysis {
namespace {

std::size_t index_of(const std::string& name) {
  return static_cast<std::size_t>(std::find(db::kMeasuredNames.begin(), db::kMeasuredNames.end(), name) -
                                  db::kMeasuredNames.begin());
}

// A run whose steady state follows the paper's picture: mu = x, arrested packings at
// phi 0.59, flows dilating above x_c.
db::BoundaryRunRecord run(double mu_s, double x, std::int64_t seed, const std::string& outcome, double t_arrest = 0) {
  db::BoundaryRunRecord r;
  r.at = {mu_s, x, 1e-4, 2000, seed};
  r.outcome = outcome;
  if (outcome == "arrest") r.t_arrest_tc = t_arrest;
  r.duration_tc = 15000;
  r.measured.assign(db::kMeasuredNames.size(), {});
  r.measured[index_of("mu")].mean = x + 0.001 * static_cast<double>(seed);
  r.measured[index_of("phi")].mean = outcome == "arrest" ? 0.590 + 0.001 * static_cast<double>(seed) : 0.575 - x / 10;
  r.measured[index_of("Z")].mean = outcome == "arrest" ? 4.1 : 3.5;
  r.measured[index_of("ac")].mean = outcome == "arrest" ? 0.5 : 0.6;
  return r;
}

const db::CriticalValueRecord* find(const std::vector<db::CriticalValueRecord>& records, double mu_s,
                                    const std::string& method, const std::string& name) {
  for (const auto& r : records) {
    if (r.mu_s == mu_s && r.method == method && r.name == name) return &r;
  }
  return nullptr;
}

// A boundary at mu_s = 0.3 with a mixed transition near 0.37 and arrest times that diverge
// towards it, and one at mu_s = 0.1 that has only flows.
std::vector<db::BoundaryRunRecord> campaign_runs() {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> scatter(0, 0.3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<db::BoundaryRunRecord> runs;
  for (double x : {0.1, 0.2, 0.3, 0.34, 0.36, 0.38, 0.4, 0.45}) {
    for (std::int64_t seed = 1; seed <= 3; ++seed) {
      const double p_arrest = 0.5 * std::erfc((x - 0.37) / 0.015 / std::sqrt(2.0));
      const double t = 30 * std::pow(0.39 - x, -1.5) * std::exp(scatter(rng));
      runs.push_back(u(rng) < p_arrest && t < 15000 ? run(0.3, x, seed, "arrest", t) : run(0.3, x, seed, "flow"));
    }
  }
  for (double x : {0.2, 0.3}) runs.push_back(run(0.1, x, 1, "flow"));
  return runs;
}

TEST(BoundaryModels, EveryBoundaryGetsBothMethodsWithIntervalsAroundTheirValues) {
  const auto records = estimate_with_models(campaign_runs());
  for (const char* method : {"outcome_model", "arrest_time"}) {
    const auto* x_c = find(records, 0.3, method, "x_c");
    ASSERT_NE(x_c, nullptr) << method;
    ASSERT_TRUE(x_c->value) << method << ": " << x_c->bound;
    EXPECT_GT(*x_c->value, 0.3);
    EXPECT_LT(*x_c->value, 0.45);
    EXPECT_LE(*x_c->low95, *x_c->low68);
    EXPECT_LE(*x_c->low68, *x_c->value);
    EXPECT_GE(*x_c->high68, *x_c->value);
    EXPECT_GE(*x_c->high95, *x_c->high68);
    EXPECT_FALSE(x_c->settings.empty());
    const auto* mu_c = find(records, 0.3, method, "mu_c");
    ASSERT_NE(mu_c, nullptr);
    ASSERT_TRUE(mu_c->value);
    // mu = x + 0.002 on average over the seeds.
    EXPECT_NEAR(*mu_c->value, *x_c->value + 0.002, 0.003) << method;
  }
  const auto* phi_c = find(records, 0.3, "outcome_model", "phi_c");
  ASSERT_NE(phi_c, nullptr);
  ASSERT_TRUE(phi_c->value);
  EXPECT_GT(*phi_c->value, 0.53);
  EXPECT_LT(*phi_c->value, 0.6);
}

TEST(BoundaryModels, OneSideAllUndecidedAndTooFewRunsGiveBoundsNeverNaN) {
  std::vector<db::BoundaryRunRecord> runs = campaign_runs();
  for (double x : {0.2, 0.3}) runs.push_back(run(0.01, x, 1, "undecided"));
  runs.push_back(run(0.001, 0.2, 1, "arrest", 100));
  const auto records = estimate_with_models(runs);
  const auto* flows = find(records, 0.1, "outcome_model", "x_c");
  ASSERT_NE(flows, nullptr);
  EXPECT_FALSE(flows->value);
  EXPECT_EQ(flows->bound, "< 0.2");
  const auto* undecided = find(records, 0.01, "outcome_model", "x_c");
  ASSERT_NE(undecided, nullptr);
  EXPECT_EQ(undecided->bound, "< 0.2");
  EXPECT_NE(undecided->note.find("2 undecided counted as flows"), std::string::npos) << undecided->note;
  const auto* single = find(records, 0.001, "outcome_model", "x_c");
  ASSERT_NE(single, nullptr);
  EXPECT_EQ(single->bound, "too few stress ratios");
  const auto* no_time = find(records, 0.1, "arrest_time", "x_c");
  ASSERT_NE(no_time, nullptr);
  EXPECT_FALSE(no_time->value);
  EXPECT_FALSE(no_time->bound.empty());
  for (const auto& r : records) {
    EXPECT_TRUE(r.value || !r.bound.empty()) << r.method << " " << r.name;
    if (r.value) {
      EXPECT_FALSE(std::isnan(*r.value)) << r.method << " " << r.name;
    }
    EXPECT_FALSE(std::isnan(r.error)) << r.method << " " << r.name;
  }
}

TEST(BoundaryModels, TheNoteSaysHowFarXcMovesWhenUndecidedRunsCountAsArrests) {
  std::vector<db::BoundaryRunRecord> runs = campaign_runs();
  runs.push_back(run(0.3, 0.42, 4, "undecided"));
  runs.push_back(run(0.3, 0.42, 5, "undecided"));
  const auto as_flows = estimate_with_models(runs, UndecidedAs::kFlow);
  const auto as_arrests = estimate_with_models(runs, UndecidedAs::kArrest);
  const auto* a = find(as_flows, 0.3, "outcome_model", "x_c");
  const auto* b = find(as_arrests, 0.3, "outcome_model", "x_c");
  ASSERT_TRUE(a && a->value && b && b->value);
  EXPECT_GT(*b->value, *a->value);
  const std::string shift = fmt::format("{:+.3g}", *b->value - *a->value);
  EXPECT_NE(a->note.find("2 undecided counted as flows (as arrests: x_c " + shift + ")"), std::string::npos) << a->note;
  EXPECT_NE(a->settings.find("\"undecided\":\"flow\""), std::string::npos);
  EXPECT_NE(b->settings.find("\"undecided\":\"arrest\""), std::string::npos);
}

}  // namespace
}  // namespace flowarrest::analysis
