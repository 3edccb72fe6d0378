// The offset of points from a reference line: synthetic points drawn about a known line, the
// 95% interval's coverage of the true offset over many draws, and its refusals.
#include "analysis/line_offset.h"

#include <gtest/gtest.h>

#include <random>

namespace flowarrest::analysis {
namespace {

struct Draw {
  std::vector<double> xs, ys;
};

// n points at x uniform in [lo, hi], y = 0.02 + 0.25 x + shift + N(0, sigma): a^c/Z against mu
// for arrested states, roughly, with a path's shift.
Draw draw(std::mt19937_64& rng, int n, double lo, double hi, double shift, double sigma) {
  std::uniform_real_distribution<double> x(lo, hi);
  std::normal_distribution<double> noise(0.0, sigma);
  Draw d;
  for (int i = 0; i < n; ++i) {
    d.xs.push_back(x(rng));
    d.ys.push_back(0.02 + 0.25 * d.xs.back() + shift + noise(rng));
  }
  return d;
}

double coverage(double shift, int reference_points, int points, double lo, double hi) {
  std::mt19937_64 rng(20261221);
  const int trials = 2000;
  int covered = 0;
  for (int k = 0; k < trials; ++k) {
    const Draw ref = draw(rng, reference_points, 0.0, 0.35, 0.0, 0.004);
    const Draw path = draw(rng, points, lo, hi, shift, 0.006);
    const auto o = offset_from_line(fit_line(ref.xs, ref.ys), path.xs, path.ys).offset;
    if (!o) ADD_FAILURE() << "no offset";
    if (o && o->low95 <= shift && shift <= o->high95) ++covered;
  }
  return static_cast<double>(covered) / trials;
}

// Over 2000 draws the 95% interval covers the true offset 95% of the time, within the
// binomial spread (sd 0.5%) and the Welch approximation's error: [0.935, 0.965].
TEST(LineOffset, The95IntervalCoversTheTrueOffset) {
  for (const double shift : {0.0, 0.03}) {
    EXPECT_NEAR(coverage(shift, 12, 6, 0.1, 0.3), 0.95, 0.015) << "inside the reference's range, shift " << shift;
    EXPECT_NEAR(coverage(shift, 12, 4, 0.4, 0.5), 0.95, 0.015) << "beyond it (extrapolated), shift " << shift;
  }
}

// On the line exactly, the offset is zero; shifted by a constant, it is that constant, and
// the line's own error is in the interval however tight the points are.
TEST(LineOffset, AnExactShiftIsFoundAndTheLinesErrorCounts) {
  const std::vector<double> rx = {0.0, 0.1, 0.2, 0.3}, ry = {0.0, 0.11, 0.19, 0.3};
  const LineFit ref = fit_line(rx, ry);
  const std::vector<double> xs = {0.1, 0.2, 0.3};
  std::vector<double> ys;
  for (const double x : xs) ys.push_back(ref.intercept + ref.slope * x + 0.05);
  const auto o = offset_from_line(ref, xs, ys).offset;
  ASSERT_TRUE(o);
  EXPECT_NEAR(o->offset, 0.05, 1e-12);
  EXPECT_GT(o->error, 0) << "the reference line's uncertainty";
  EXPECT_NEAR(o->degrees_of_freedom, 2, 1e-9) << "all of it from the reference's n - 2";
}

TEST(LineOffset, TooFewPointsAreRefusedWithTheReason) {
  const LineFit ref = fit_line({0.0, 0.1, 0.2}, {0.0, 0.1, 0.21});
  EXPECT_NE(offset_from_line(ref, {0.1}, {0.1}).why_not.find("at least two"), std::string::npos);
  const LineFit two = fit_line({0.0, 0.1}, {0.0, 0.1});
  EXPECT_NE(offset_from_line(two, {0.1, 0.2}, {0.1, 0.2}).why_not.find("at least three"), std::string::npos);
  EXPECT_FALSE(offset_from_line(ref, {0.1, 0.2}, {0.1}).offset);
}

}  // namespace
}  // namespace flowarrest::analysis
