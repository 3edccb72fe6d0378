#include "analysis/finite_size.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <stdexcept>
#include <vector>

namespace flowarrest::analysis {
namespace {

// mu_c(N) as the validation measures it at mu_s = 0.3: about 0.40 at N = 500 falling to
// 0.37 at 8000, each value known to a standard error of 0.004.
struct Truth {
  double limit = 0.36, amplitude = 0.9, exponent = 0.5;
  double at(double n) const { return limit + amplitude * std::pow(n, -exponent); }
};

std::vector<SizePoint> measured(const Truth& t, const std::vector<double>& sizes, double error, std::mt19937_64& rng) {
  std::normal_distribution<double> z;
  std::vector<SizePoint> points;
  for (double n : sizes) points.push_back({n, t.at(n) + error * z(rng), error});
  return points;
}

TEST(FiniteSize, ExactPointsGiveTheTruthAndANarrowInterval) {
  const Truth t;
  std::vector<SizePoint> points;
  for (double n : {500.0, 2000.0, 8000.0, 32000.0}) points.push_back({n, t.at(n), 1e-4});
  const FiniteSizeEstimate e = fit_finite_size(points);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e.limit, t.limit, 1e-6);
  EXPECT_NEAR(e.amplitude, t.amplitude, 1e-4);
  EXPECT_NEAR(e.exponent, t.exponent, 1e-4);
  EXPECT_NEAR(e.chi_squared, 0, 1e-8);
  EXPECT_EQ(e.degrees_of_freedom, 1);
  EXPECT_TRUE(e.interval95.contains(t.limit));
  EXPECT_TRUE(e.interval95.bounded());
  EXPECT_LT(e.interval68.half_width(), e.interval95.half_width());
}

TEST(FiniteSize, TheProfileIsTheMinimumAtTheEstimateAndRisesAway) {
  std::mt19937_64 rng(3);
  const auto points = measured(Truth{}, {500, 1000, 2000, 4000, 8000, 16000}, 0.004, rng);
  const FiniteSizeEstimate e = fit_finite_size(points);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(finite_size_profile(points, e.limit), e.chi_squared, 1e-6);
  EXPECT_NEAR(finite_size_profile(points, e.interval95.low), e.chi_squared + 3.841, 1e-3);
  EXPECT_NEAR(finite_size_profile(points, e.interval95.high), e.chi_squared + 3.841, 1e-3);
  EXPECT_GT(finite_size_profile(points, e.limit + 0.05), e.chi_squared);
}

TEST(FiniteSize, TooFewSizesAreRefusedAndBadPointsThrow) {
  const std::vector<SizePoint> two{{500, 0.40, 0.004}, {2000, 0.39, 0.004}};
  EXPECT_EQ(fit_finite_size(two).fit, SizeFit::kTooFewSizes);
  EXPECT_TRUE(std::isnan(fit_finite_size(two).limit));
  // A fixed exponent leaves two parameters, which two sizes determine.
  FiniteSizeSettings fixed;
  fixed.exponent = 0.5;
  EXPECT_TRUE(fit_finite_size(two, fixed).has_value());
  // Repeats of one size are not more sizes.
  const std::vector<SizePoint> repeats{{500, 0.40, 0.004}, {500, 0.41, 0.004}, {2000, 0.39, 0.004}};
  EXPECT_EQ(fit_finite_size(repeats).fit, SizeFit::kTooFewSizes);
  EXPECT_THROW(fit_finite_size(std::vector<SizePoint>{{500, 0.4, 0}}), std::invalid_argument);
  EXPECT_THROW(fit_finite_size(std::vector<SizePoint>{{0, 0.4, 0.01}}), std::invalid_argument);
  EXPECT_THROW(fit_finite_size(std::vector<SizePoint>{{500, NAN, 0.01}}), std::invalid_argument);
  FiniteSizeSettings empty_range;
  empty_range.min_exponent = 1, empty_range.max_exponent = 1;
  EXPECT_THROW(fit_finite_size(two, empty_range), std::invalid_argument);
}

struct Coverage {
  int campaigns = 0, covered95 = 0, covered68 = 0;
  double error_sum = 0, error_sq = 0;
};

Coverage coverage_over(int campaigns, const std::vector<double>& sizes, const FiniteSizeSettings& settings,
                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Coverage c;
  const Truth t;
  for (int i = 0; i < campaigns; ++i) {
    const FiniteSizeEstimate e = fit_finite_size(measured(t, sizes, 0.004, rng), settings);
    ++c.campaigns;
    c.covered95 += e.interval95.contains(t.limit);
    c.covered68 += e.interval68.contains(t.limit);
    c.error_sum += e.limit - t.limit;
    c.error_sq += (e.limit - t.limit) * (e.limit - t.limit);
  }
  return c;
}

// bias_in_spreads: how far the mean error may lie from zero, in units of the estimates' spread;
// 0 asks for unbiasedness within three standard errors of the mean.
// max95: the highest 95% coverage accepted (0.97 unless the model's bounds can only widen it).
void expect_coverage(const Coverage& c, const char* what, double bias_in_spreads = 0, double max95 = 0.97) {
  const double p95 = double(c.covered95) / c.campaigns, p68 = double(c.covered68) / c.campaigns;
  const double mean = c.error_sum / c.campaigns;
  const double spread = std::sqrt(c.error_sq / c.campaigns - mean * mean);
  std::cout << what << ": 95% covers " << p95 << ", 68% covers " << p68 << ", bias " << mean << " (spread "
            << spread << ")\n";
  // 1000 campaigns: the binomial standard error of a 95% coverage is 0.007, of 68% 0.015.
  EXPECT_GE(p95, 0.93) << what;
  EXPECT_LE(p95, max95) << what;
  EXPECT_GE(p68, 0.64) << what;
  EXPECT_LE(p68, 0.73) << what;
  if (bias_in_spreads == 0) {
    EXPECT_LT(std::fabs(mean), 3 * spread / std::sqrt(c.campaigns)) << what;
  } else {
    EXPECT_LT(std::fabs(mean), bias_in_spreads * spread) << what;
  }
}

TEST(FiniteSize, FixedExponentIntervalsCoverTheTruth) {
  FiniteSizeSettings fixed;
  fixed.exponent = 0.5;
  expect_coverage(coverage_over(1000, {500, 2000, 8000, 10000}, fixed, 17), "fixed exponent, N 500..10^4");
}

// With the exponent free the model is not linear: the estimate of y_inf is biased by a
// fraction of its spread (a quarter with eight sizes, a half with four), which the interval
// absorbs, so the bias is bounded by the spread rather than by standard errors.
TEST(FiniteSize, FreeExponentIntervalsCoverTheTruthOverManySizes) {
  expect_coverage(coverage_over(1000, {250, 500, 1000, 2000, 4000, 8000, 16000, 32000}, {}, 23),
                  "free exponent, N 250..32000", 1.0);
}

// Four sizes spanning a factor 20 hardly determine the exponent: its profile reaches the bounds
// of its range, where it is cut, and a cut profile can only widen the interval on y_inf. So
// the 95% interval may over-cover here (up to 0.99 is accepted; 1.0 would mean it says
// nothing), but never under-cover.
TEST(FiniteSize, FreeExponentIntervalsCoverTheTruthAtTheValidationsSizes) {
  expect_coverage(coverage_over(1000, {500, 2000, 8000, 10000}, {}, 29), "free exponent, N 500, 2000, 8000, 10^4",
                  1.0, 0.99);
}

TEST(FiniteSize, FreeExponentIntervalsCoverTheTruthWithThreeSizes) {
  expect_coverage(coverage_over(1000, {500, 2000, 8000}, {}, 31), "free exponent, N 500, 2000, 8000", 1.0, 0.99);
}

}  // namespace
}  // namespace flowarrest::analysis
