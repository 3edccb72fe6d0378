#include "analysis/outcome_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <cstdint>
#include <random>
#include <vector>

#include "analysis/internal/normal_log_cdf.h"

namespace flowarrest::analysis {
namespace {

// Uniform in [0, 1) from the generator's bits, the same on every platform.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// A synthetic boundary: each run at x arrests with probability Phi((x_c - x) / s), or below
// x_c exactly when s = 0.
struct Truth {
  double x_c, s;
};

bool arrests(const Truth& t, double x, std::mt19937_64& rng) {
  if (t.s == 0) return x < t.x_c;
  return uniform(rng) < normal_cdf((t.x_c - x) / t.s);
}

// A fixed design of the kind a campaign's grid gives: nine stress ratios around a guess that
// misses the truth, about 2.4 widths to each side, three seeds each.
std::vector<BinaryOutcome> campaign(const Truth& t, double guess, double spacing, std::mt19937_64& rng) {
  std::vector<BinaryOutcome> runs;
  for (int k = -4; k <= 4; ++k) {
    const double x = guess + k * spacing;
    for (int seed = 0; seed < 3; ++seed) runs.push_back({x, arrests(t, x, rng)});
  }
  return runs;
}

struct Coverage {
  int campaigns = 0, estimated = 0, bounded = 0, covered95 = 0, covered68 = 0;
  double bias_sum = 0, bias_sq = 0, width95_sum = 0;
};

Coverage coverage_over(int campaigns, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double widths[] = {0.01, 0.02, 0.05};
  Coverage c;
  for (int i = 0; i < campaigns; ++i) {
    const double s = widths[i % 3];
    const Truth truth{0.3 + (uniform(rng) - 0.5) * 2 * s, s};
    const std::vector<BinaryOutcome> runs = campaign(truth, 0.3, 0.6 * s, rng);
    const ThresholdEstimate e = fit_outcome_model(runs);
    ++c.campaigns;
    EXPECT_TRUE(e.has_value() || e.fit == ThresholdFit::kOneSided) << to_string(e.fit);
    if (!e.has_value()) continue;
    c.covered95 += e.interval95.contains(truth.x_c);
    c.covered68 += e.interval68.contains(truth.x_c);
    if (e.interval95.bounded()) c.width95_sum += e.interval95.half_width() / s, ++c.bounded;
    if (e.fit == ThresholdFit::kEstimated) {
      ++c.estimated;
      const double error = (e.x_c - truth.x_c) / s;
      c.bias_sum += error;
      c.bias_sq += error * error;
    }
  }
  return c;
}

const Coverage& thousand_campaigns() {
  static const Coverage c = coverage_over(1000, 20261221);
  return c;
}

// Over 1000 campaigns the binomial standard error of a 95% coverage is 0.7%: 93 to 97% is
// the band a correct interval falls in. Checked by hand (docs/critical-values.md): the
// cutoff halved (95% intervals a third narrower) covers 84%, doubled (two thirds wider) 99.7%.
TEST(OutcomeModel, IntervalsCoverTheTruthAtTheirNominalRate) {
  const Coverage& c = thousand_campaigns();
  const double coverage95 = double(c.covered95) / c.campaigns;
  const double coverage68 = double(c.covered68) / c.campaigns;
  EXPECT_GE(coverage95, 0.93);
  EXPECT_LE(coverage95, 0.97);
  // 68.3% over 1000: a standard error of 1.5%.
  EXPECT_GE(coverage68, 0.683 - 0.045);
  EXPECT_LE(coverage68, 0.683 + 0.045);
  EXPECT_GT(c.estimated, 900) << "separation should be rare in this design";
  std::cout << "coverage 95%: " << coverage95 << ", 68%: " << coverage68 << ", mean 95% half-width "
            << c.width95_sum / c.bounded << " s (" << c.campaigns - c.bounded << " unbounded), " << c.estimated << " estimated of " << c.campaigns << "\n";
}

TEST(OutcomeModel, EstimatesAreUnbiasedWithinTheirSpread) {
  const Coverage& c = thousand_campaigns();
  const double mean = c.bias_sum / c.estimated;
  const double sd = std::sqrt(c.bias_sq / c.estimated - mean * mean);
  EXPECT_LT(std::fabs(mean), 3 * sd / std::sqrt(c.estimated)) << "mean error " << mean << " s, spread " << sd << " s";
}

TEST(OutcomeModel, ASharpStepIsSeparatedAndItsIntervalHoldsTheBracket) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Truth truth{0.3 + (uniform(rng) - 0.5) * 0.04, 0};
    const std::vector<BinaryOutcome> runs = campaign(truth, 0.3, 0.01, rng);
    const ThresholdEstimate e = fit_outcome_model(runs);
    ASSERT_EQ(e.fit, ThresholdFit::kSeparated);
    EXPECT_TRUE(e.interval68.contains(truth.x_c));
    EXPECT_TRUE(std::isnan(e.width));
    // The bracket: the grid points on either side of the truth.
    const double below = 0.3 + 0.01 * std::floor((truth.x_c - 0.3) / 0.01);
    EXPECT_LE(e.interval68.low, below + 1e-12);
    EXPECT_GE(e.interval68.high, below + 0.01 - 1e-12);
    EXPECT_LE(e.interval95.low, e.interval68.low);
    EXPECT_GE(e.interval95.high, e.interval68.high);
    EXPECT_TRUE(e.interval95.bounded());
  }
}

TEST(OutcomeModel, SeparationGivesAtLeastTheBracketNeverAZeroWidthInterval) {
  std::vector<BinaryOutcome> runs;
  for (int seed = 0; seed < 3; ++seed) {
    for (double x : {0.1, 0.2}) runs.push_back({x, true});
    for (double x : {0.3, 0.4}) runs.push_back({x, false});
  }
  const ThresholdEstimate e = fit_outcome_model(runs);
  EXPECT_EQ(e.fit, ThresholdFit::kSeparated);
  EXPECT_DOUBLE_EQ(e.x_c, 0.25);
  EXPECT_TRUE(std::isnan(e.width));
  // Beyond the bracket on both sides, and bounded: the penalty keeps the slope finite.
  EXPECT_LT(e.interval95.low, 0.2);
  EXPECT_GT(e.interval95.high, 0.3);
  ASSERT_TRUE(e.interval95.bounded());
  EXPECT_LE(e.interval68.low, 0.2);
  EXPECT_GE(e.interval68.high, 0.3);
  // Where the penalised profile falls the cutoff below its maximum.
  double top = -1e300;
  for (double x = 0.2; x <= 0.3; x += 1e-4) top = std::max(top, profile_log_likelihood(runs, x));
  EXPECT_NEAR(top - profile_log_likelihood(runs, e.interval95.low), 3.841458820694124 / 2, 1e-3);
  EXPECT_NEAR(top - profile_log_likelihood(runs, e.interval95.high), 3.841458820694124 / 2, 1e-3);
}

TEST(OutcomeModel, BothOutcomesAtOnePointAndNoneOutOfOrderIsSeparatedThere) {
  const std::vector<BinaryOutcome> runs = {{0.1, true}, {0.2, true}, {0.2, false}, {0.3, false}};
  const ThresholdEstimate e = fit_outcome_model(runs);
  EXPECT_EQ(e.fit, ThresholdFit::kSeparated);
  EXPECT_DOUBLE_EQ(e.x_c, 0.2);
  EXPECT_LT(e.interval68.low, 0.2);
  EXPECT_GT(e.interval68.high, 0.2);
  EXPECT_FALSE(std::isnan(e.interval95.low));
}

TEST(OutcomeModel, OneSideIsABound) {
  const ThresholdEstimate arrested = fit_outcome_model(std::vector<BinaryOutcome>{{0.1, true}, {0.3, true}});
  EXPECT_EQ(arrested.fit, ThresholdFit::kOneSided);
  EXPECT_EQ(arrested.bound, "> 0.3");
  EXPECT_FALSE(arrested.has_value());
  const ThresholdEstimate flowing = fit_outcome_model(std::vector<BinaryOutcome>{{0.1, false}, {0.3, false}});
  EXPECT_EQ(flowing.bound, "< 0.1");
}

TEST(OutcomeModel, TooFewRunsAndNoTrendAreRefusedWithoutNaNIntervals) {
  EXPECT_EQ(fit_outcome_model(std::vector<BinaryOutcome>{}).fit, ThresholdFit::kTooFewRuns);
  EXPECT_EQ(fit_outcome_model(std::vector<BinaryOutcome>{{0.2, true}, {0.2, false}}).fit, ThresholdFit::kTooFewRuns);
  const ThresholdEstimate inverted =
      fit_outcome_model(std::vector<BinaryOutcome>{{0.1, false}, {0.1, false}, {0.3, true}, {0.3, true}});
  EXPECT_EQ(inverted.fit, ThresholdFit::kNoTrend);
  EXPECT_FALSE(inverted.has_value());
}

TEST(OutcomeModel, MixedPointsEnterTheEstimate) {
  // The case a bracket cannot use: two mixed points between the sides. The estimate lies
  // between them, its interval inside the bracket of the pure sides.
  std::vector<BinaryOutcome> runs = {{0.30, true}, {0.30, true}, {0.30, true},  {0.34, true},
                                     {0.34, true}, {0.34, false}, {0.38, true}, {0.38, false},
                                     {0.38, false}, {0.42, false}, {0.42, false}, {0.42, false}};
  const ThresholdEstimate e = fit_outcome_model(runs);
  ASSERT_EQ(e.fit, ThresholdFit::kEstimated);
  EXPECT_GT(e.x_c, 0.34);
  EXPECT_LT(e.x_c, 0.38);
  EXPECT_GE(e.interval68.low, 0.30);
  EXPECT_LE(e.interval68.high, 0.42);
  EXPECT_LT(e.interval68.low, e.x_c);
  EXPECT_GT(e.interval68.high, e.x_c);
  EXPECT_LE(e.interval95.low, e.interval68.low);
  EXPECT_GE(e.interval95.high, e.interval68.high);
  // By symmetry of the data about 0.36.
  EXPECT_NEAR(e.x_c, 0.36, 1e-6);
}

TEST(OutcomeModel, TheProfileFallsByTheChiSquaredQuantileAtTheIntervalEnds) {
  std::mt19937_64 rng(11);
  const std::vector<BinaryOutcome> runs = campaign({0.31, 0.02}, 0.3, 0.012, rng);
  const ThresholdEstimate e = fit_outcome_model(runs);
  ASSERT_EQ(e.fit, ThresholdFit::kEstimated);
  const double top = profile_log_likelihood(runs, e.x_c);
  EXPECT_NEAR(top - profile_log_likelihood(runs, e.interval95.low), 3.841458820694124 / 2, 1e-6);
  EXPECT_NEAR(top - profile_log_likelihood(runs, e.interval95.high), 3.841458820694124 / 2, 1e-6);
  EXPECT_NEAR(top - profile_log_likelihood(runs, e.interval68.low), 0.5, 1e-6);
  EXPECT_LE(profile_log_likelihood(runs, e.x_c + 1e-4), top);
  EXPECT_LE(profile_log_likelihood(runs, e.x_c - 1e-4), top);
}

TEST(NormalLogCdf, MatchesTheDirectFormulaAndStaysFiniteInTheFarTail) {
  for (double z : {-25.0, -5.0, -1.0, 0.0, 1.0, 5.0}) {
    EXPECT_NEAR(internal::normal_log_cdf(z), std::log(normal_cdf(z)), 1e-12 * std::fabs(std::log(normal_cdf(z))) + 1e-15);
  }
  // Across the switch to the asymptotic series, and far beyond where erfc underflows.
  EXPECT_NEAR(internal::normal_log_cdf(-30.0001), internal::normal_log_cdf(-29.9999), 0.01);
  EXPECT_TRUE(std::isfinite(internal::normal_log_cdf(-1e3)));
  EXPECT_NEAR(internal::normal_log_cdf(-1e3), -0.5e6 - std::log(1e3) - 0.5 * std::log(2 * M_PI) + std::log1p(-1e-6), 1e-6);
}

}  // namespace
}  // namespace flowarrest::analysis
