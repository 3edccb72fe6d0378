#include "analysis/critical_point.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace flowarrest::analysis {
namespace {

RunObservables run(double x, bool arrested, double mu, double phi = kNaN) {
  RunObservables r;
  r.x = x, r.arrested = arrested, r.mu = mu, r.phi = phi;
  return r;
}

TEST(InternalStressRatioAtXc, ReadsTheLineAtXcAndCarriesTheIntervalThroughIt) {
  // mu = 0.01 + 1.1 x exactly at four ratios: no scatter, so the ends map exactly.
  std::vector<RunObservables> runs;
  for (double x : {0.22, 0.30, 0.34, 0.38, 0.42, 0.50}) runs.push_back(run(x, x < 0.36, 0.01 + 1.1 * x));
  const auto v = internal_stress_ratio_at(runs, 0.36, {0.35, 0.37}, {0.34, 0.38});
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->value, 0.01 + 1.1 * 0.36, 1e-12);
  EXPECT_NEAR(v->interval68.low, 0.01 + 1.1 * 0.35, 1e-12);
  EXPECT_NEAR(v->interval68.high, 0.01 + 1.1 * 0.37, 1e-12);
  EXPECT_NEAR(v->interval95.high, 0.01 + 1.1 * 0.38, 1e-12);
}

TEST(InternalStressRatioAtXc, UsesOnlyTheNearestRatiosAndWidensByTheLinesScatter) {
  // Far points on another line must not matter; scatter near x_c widens the interval beyond
  // the mapped ends.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0, 0.005);
  std::vector<RunObservables> runs = {run(0.0, true, 0.5), run(0.6, false, -1)};
  for (double x : {0.30, 0.34, 0.38, 0.42})
    for (int seed = 0; seed < 3; ++seed) runs.push_back(run(x, x < 0.36, x + noise(rng)));
  const auto v = internal_stress_ratio_at(runs, 0.36, {0.355, 0.365}, {0.35, 0.37});
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->value, 0.36, 0.01);
  EXPECT_LT(v->interval95.low, v->value - 0.01);
  EXPECT_GT(v->interval95.high, v->value + 0.01);
  EXPECT_LE(v->interval95.low, v->interval68.low);
  EXPECT_GE(v->interval95.high, v->interval68.high);
}

TEST(InternalStressRatioAtXc, UnboundedEndsStayUnboundedAndOneRatioIsNotEnough) {
  std::vector<RunObservables> runs = {run(0.3, true, 0.3), run(0.4, false, 0.4)};
  const auto v = internal_stress_ratio_at(runs, 0.35, {0.34, 0.36}, {0.2, kInfinity});
  ASSERT_TRUE(v);
  EXPECT_TRUE(std::isinf(v->interval95.high));
  EXPECT_NEAR(v->interval95.low, 0.2, 1e-12);
  EXPECT_FALSE(internal_stress_ratio_at(std::vector<RunObservables>{run(0.3, true, 0.3), run(0.3, false, 0.31)}, 0.3,
                                        {}, {}));
}

// A boundary whose arrested side has phi ~ N(0.590, 0.004) and flowing side N(0.570, 0.01),
// three runs each: the midpoint's 95% interval must hold the true 0.580 in 93 to 97% of 1000
// such boundaries (a binomial standard error of 0.7%). A bootstrap over the runs, tried first,
// covers 79% here (percentile interval of 2000 resamples): with three runs a side its resamples
// underestimate the spread.
TEST(BoundaryValueAtXc, TheMidpointsIntervalCoversTheTruthAtItsNominalRate) {
  std::mt19937_64 rng(20261221);
  std::normal_distribution<double> arrested(0.590, 0.004), flowing(0.570, 0.01);
  int covered95 = 0, covered68 = 0;
  for (int i = 0; i < 1000; ++i) {
    std::vector<RunObservables> runs;
    for (int seed = 0; seed < 3; ++seed) {
      runs.push_back(run(0.34, true, 0.34, arrested(rng)));
      runs.push_back(run(0.38, false, 0.38, flowing(rng)));
    }
    const auto v = boundary_value_at(runs, 0.36, Observable::kPhi);
    ASSERT_TRUE(v);
    covered95 += v->interval95.contains(0.580);
    covered68 += v->interval68.contains(0.580);
  }
  EXPECT_GE(covered95, 930);
  EXPECT_LE(covered95, 970);
  EXPECT_GE(covered68, 683 - 45);
  EXPECT_LE(covered68, 683 + 45);
}

TEST(BoundaryValueAtXc, TakesEachSideAtTheRatioNearestXcWhateverTheStatePointsOutcome) {
  // A mixed point at 0.36 gives its arrested run to the arrested side and its flowing runs to
  // the flowing side; the runs further out are not used.
  const std::vector<RunObservables> runs = {run(0.30, true, 0.3, 0.60),  run(0.36, true, 0.36, 0.59),
                                            run(0.36, false, 0.36, 0.57), run(0.36, false, 0.36, 0.575),
                                            run(0.42, false, 0.42, 0.55)};
  const auto v = boundary_value_at(runs, 0.365, Observable::kPhi);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->value, (0.59 + 0.5725) / 2, 1e-12);
  // One arrested run borrows the flowing side's variance: bounded.
  EXPECT_TRUE(v->interval95.bounded());
  EXPECT_TRUE(v->interval95.contains(v->value));
}

TEST(BoundaryValueAtXc, AMissingSideIsNothingAndOneRunASideIsUnbounded) {
  EXPECT_FALSE(boundary_value_at(std::vector<RunObservables>{run(0.3, true, 0.3, 0.59)}, 0.35, Observable::kPhi));
  const auto v = boundary_value_at(std::vector<RunObservables>{run(0.3, true, 0.3, 0.59), run(0.4, false, 0.4, 0.57)},
                                   0.35, Observable::kPhi);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->value, 0.58, 1e-12);
  EXPECT_FALSE(v->interval95.bounded());
  EXPECT_FALSE(std::isnan(v->interval95.low));
}

}  // namespace
}  // namespace flowarrest::analysis
