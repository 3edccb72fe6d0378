#include "analysis/line_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace flowarrest::analysis {
namespace {

TEST(LineFit, ExactLineHasNoResidual) {
  const auto line = fit_line({0, 1, 2, 3}, {1, 3, 5, 7});
  EXPECT_NEAR(line.slope, 2, 1e-14);
  EXPECT_NEAR(line.intercept, 1, 1e-14);
  EXPECT_NEAR(line.residual, 0, 1e-26);
  EXPECT_NEAR(line.slope_error(), 0, 1e-13);
}

// For y = x + e with e = (+1, -1, -1, +1) at x = 0..3 the slope stays 1 (e is orthogonal to
// x - mean x), the residual is 4 and the slope's standard error is sqrt(4 / 2 / 5).
TEST(LineFit, SlopeErrorIsTheTextbookStandardError) {
  const auto line = fit_line({0, 1, 2, 3}, {1, 0, 1, 4});
  EXPECT_NEAR(line.slope, 1, 1e-14);
  EXPECT_NEAR(line.residual, 4, 1e-13);
  EXPECT_NEAR(line.slope_error(), std::sqrt(0.4), 1e-13);
}

TEST(LineFit, TwoPointsLeaveNoErrorEstimate) {
  const auto line = fit_line({1, 2}, {3, 5});
  EXPECT_EQ(line.points, 2);
  EXPECT_EQ(line.slope_error(), 0);
}

TEST(LineFit, RefusesDegenerateInput) {
  EXPECT_THROW(fit_line({1, 1, 1}, {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(fit_line({1, 2}, {1}), std::invalid_argument);
}

TEST(PowerLaw, RecoversAmplitudeAndExponent) {
  std::vector<double> x, y;
  for (double v : {1e-4, 1e-3, 3e-3, 1e-2, 5e-2}) {
    x.push_back(v);
    y.push_back(0.7 * std::pow(v, 0.45));
  }
  const auto result = fit_power_law(x, y);
  ASSERT_TRUE(result.fit) << result.why_not;
  EXPECT_NEAR(result.fit->exponent, 0.45, 1e-12);
  EXPECT_NEAR(result.fit->amplitude, 0.7, 1e-12);
  EXPECT_EQ(result.fit->points, 5);
}

TEST(PowerLaw, IgnoresNonPositivePointsAndSaysWhenTooFewRemain) {
  const auto with_negative = fit_power_law({0.01, 0.1, 1, 2}, {0.1, 1, 10, -1});
  ASSERT_TRUE(with_negative.fit);
  EXPECT_EQ(with_negative.fit->points, 3);
  EXPECT_NEAR(with_negative.fit->exponent, 1, 1e-12);

  const auto too_few = fit_power_law({0.01, 0.1, 0}, {-0.1, 1, 1});
  EXPECT_FALSE(too_few.fit);
  EXPECT_NE(too_few.why_not.find("has 1"), std::string::npos) << too_few.why_not;
}

}  // namespace
}  // namespace flowarrest::analysis
