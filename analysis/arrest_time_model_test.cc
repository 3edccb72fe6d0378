#include "analysis/arrest_time_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <vector>

namespace flowarrest::analysis {
namespace {

// A synthetic boundary drawn from the model itself: below x_c a run arrests after
// A (x_c - x)^-beta e^(sigma z); one that would take longer than t_max flows to t_max.
struct Truth {
  double x_c, log_A, beta, sigma, t_max;
};

TimedOutcome draw(const Truth& t, double x, std::mt19937_64& rng) {
  if (x >= t.x_c) return {x, false, t.t_max};
  const double log_t = t.log_A - t.beta * std::log(t.x_c - x) + t.sigma * std::normal_distribution<double>()(rng);
  if (log_t >= std::log(t.t_max)) return {x, false, t.t_max};
  return {x, true, std::exp(log_t)};
}

// Nine stress ratios 0.03 apart from 0.12 to 0.36, three seeds each: the divergence point
// (0.3 +- 0.02) lies among the upper points, so the nearest runs are censored.
std::vector<TimedOutcome> campaign(const Truth& t, std::mt19937_64& rng) {
  std::vector<TimedOutcome> runs;
  for (int k = 0; k < 9; ++k)
    for (int seed = 0; seed < 3; ++seed) runs.push_back(draw(t, 0.12 + 0.03 * k, rng));
  return runs;
}

Truth random_truth(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  // t ~ 30 (x_c - x)^-1.5 t_c: some 10^3 t_c 0.06 below x_c, as the paper's boundaries show;
  // t_max 1.5 10^4 censors the runs within about 0.015 of x_c.
  return {0.28 + 0.04 * u(rng), std::log(30.0), 1.2 + 0.6 * u(rng), 0.2 + 0.3 * u(rng), 1.5e4};
}

TEST(ArrestTimeModel, RecoversTheTruthFromAnUncensoredDenseCampaign) {
  std::mt19937_64 rng(5);
  const Truth truth{0.3, std::log(30.0), 1.5, 0.05, 1e12};
  std::vector<TimedOutcome> runs;
  for (int k = 0; k < 20; ++k)
    for (int seed = 0; seed < 5; ++seed) runs.push_back(draw(truth, 0.1 + 0.01 * k, rng));
  const DivergenceEstimate e = fit_arrest_time_model(runs);
  ASSERT_EQ(e.fit, DivergenceFit::kEstimated);
  EXPECT_NEAR(e.x_c, 0.3, 3e-3);
  EXPECT_NEAR(e.beta, 1.5, 0.1);
  EXPECT_NEAR(e.sigma, 0.05, 0.01);
  EXPECT_TRUE(e.interval95.contains(e.x_c));
  EXPECT_LT(e.interval95.half_width(), 0.01);
  EXPECT_EQ(e.censored, 0);
}

struct Coverage {
  int campaigns = 0, estimated = 0, covered95 = 0, covered68 = 0;
  double error_sum = 0, error_sq = 0;
};

Coverage coverage_over(int campaigns, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Coverage c;
  for (int i = 0; i < campaigns; ++i) {
    const Truth truth = random_truth(rng);
    const std::vector<TimedOutcome> runs = campaign(truth, rng);
    const DivergenceEstimate e = fit_arrest_time_model(runs);
    ++c.campaigns;
    if (!e.has_value()) continue;
    ++c.estimated;
    c.covered95 += e.interval95.contains(truth.x_c);
    c.covered68 += e.interval68.contains(truth.x_c);
    c.error_sum += e.x_c - truth.x_c;
    c.error_sq += (e.x_c - truth.x_c) * (e.x_c - truth.x_c);
  }
  return c;
}

// Over 1000 campaigns a correct 95% interval covers in 93 to 97% of them (a binomial
// standard error of 0.7%). Checked by hand (docs/critical-values.md): the cutoff halved (95%
// intervals 40% narrower) covers 85%, doubled (80% wider) 100%; chi^2_1's cutoff without the
// small-sample correction 93 to 94%.
TEST(ArrestTimeModel, IntervalsCoverTheTruthAtTheirNominalRate) {
  const Coverage c = coverage_over(1000, 20261221);
  ASSERT_GT(c.estimated, 950);
  const double coverage95 = double(c.covered95) / c.estimated, coverage68 = double(c.covered68) / c.estimated;
  std::cout << "coverage 95%: " << coverage95 << ", 68%: " << coverage68 << " over " << c.estimated << "\n";
  EXPECT_GE(coverage95, 0.93);
  EXPECT_LE(coverage95, 0.97);
  EXPECT_GE(coverage68, 0.683 - 0.045);
  EXPECT_LE(coverage68, 0.683 + 0.045);
  const double mean = c.error_sum / c.estimated, sd = std::sqrt(c.error_sq / c.estimated - mean * mean);
  EXPECT_LT(std::fabs(mean), 3 * sd / std::sqrt(c.estimated)) << "mean error " << mean << ", spread " << sd;
}

TEST(ArrestTimeModel, TheProfileFallsByItsSmallSampleDropAtTheIntervalEnds) {
  std::mt19937_64 rng(9);
  const std::vector<TimedOutcome> runs = campaign({0.3, std::log(30.0), 1.5, 0.3, 1.5e4}, rng);
  const DivergenceEstimate e = fit_arrest_time_model(runs);
  ASSERT_EQ(e.fit, DivergenceFit::kEstimated);
  const double top = arrest_time_profile(runs, e.x_c);
  const int n = e.arrests + e.censored;
  ASSERT_TRUE(std::isfinite(e.interval95.high));
  EXPECT_NEAR(top - arrest_time_profile(runs, e.interval95.high), arrest_time_profile_drop(n, 0.95), 1e-6);
  EXPECT_NEAR(top - arrest_time_profile(runs, e.interval68.high), arrest_time_profile_drop(n, 0.6826894921370859), 1e-6);
  double highest_arrest = 0;
  for (const TimedOutcome& r : runs) {
    if (r.arrested) highest_arrest = std::max(highest_arrest, r.x);
  }
  if (e.interval95.low > highest_arrest) {
    EXPECT_NEAR(top - arrest_time_profile(runs, e.interval95.low), arrest_time_profile_drop(n, 0.95), 1e-6);
  }
  EXPECT_LE(arrest_time_profile(runs, e.x_c + 1e-4), top);
  EXPECT_LE(arrest_time_profile(runs, e.x_c - 1e-4), top);
  // No arrest at or above x_c.
  EXPECT_EQ(arrest_time_profile(runs, 0.12), -std::numeric_limits<double>::infinity());
}

TEST(ArrestTimeModel, TheProfileDropIsExactForARegressionAndTendsToChiSquared) {
  // n log(1 + F(1, n - 3) / (n - 3)) / 2: at n = 8, F's 95% quantile is 6.6079 (tables).
  EXPECT_NEAR(arrest_time_profile_drop(8, 0.95), 4 * std::log1p(6.607890973 / 5), 1e-6);
  EXPECT_NEAR(arrest_time_profile_drop(100000, 0.95), 3.841458820694124 / 2, 1e-3);
  EXPECT_GT(arrest_time_profile_drop(20, 0.95), 3.841458820694124 / 2);
}

TEST(ArrestTimeModel, CensoredRunsMoveTheEstimate) {
  // The same arrests, with and without the runs that flowed to t_max below them: a flow at
  // x says the arrest time there exceeds t_max, which pulls x_c down towards it.
  std::mt19937_64 rng(13);
  const Truth truth{0.3, std::log(30.0), 1.5, 0.3, 1.5e4};
  const std::vector<TimedOutcome> runs = campaign(truth, rng);
  std::vector<TimedOutcome> arrests;
  for (const TimedOutcome& r : runs) {
    if (r.arrested) arrests.push_back(r);
  }
  const DivergenceEstimate with = fit_arrest_time_model(runs), without = fit_arrest_time_model(arrests);
  ASSERT_TRUE(with.has_value());
  ASSERT_TRUE(without.has_value());
  EXPECT_GT(with.censored, 0);
  EXPECT_EQ(without.censored, 0);
  EXPECT_NE(with.x_c, without.x_c);
}

TEST(ArrestTimeModel, TooFewArrestsAndNoDivergenceAreRefusedWithoutNaNIntervals) {
  EXPECT_EQ(fit_arrest_time_model(std::vector<TimedOutcome>{}).fit, DivergenceFit::kTooFewArrests);
  const std::vector<TimedOutcome> two_points = {{0.1, true, 10}, {0.1, true, 12}, {0.2, true, 30}, {0.2, true, 33}};
  EXPECT_EQ(fit_arrest_time_model(two_points).fit, DivergenceFit::kTooFewArrests);
  // Arrest times that shrink towards the flows.
  const std::vector<TimedOutcome> shrinking = {{0.1, true, 900}, {0.1, true, 1100}, {0.2, true, 300},
                                               {0.2, true, 330}, {0.3, true, 100},  {0.3, true, 90},
                                               {0.4, false, 1e4}};
  const DivergenceEstimate e = fit_arrest_time_model(shrinking);
  EXPECT_EQ(e.fit, DivergenceFit::kNoDivergence);
  EXPECT_FALSE(e.has_value());
}

}  // namespace
}  // namespace flowarrest::analysis
