#include "engine/steady_state.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/random.h"

namespace flowarrest {
namespace {

TEST(BlockAverage, MeanAndStandardErrorOfIndependentNoise) {
  Random rng(1);
  std::vector<double> series(20000);
  for (double& x : series) x = 3.0 + (rng.uniform() - 0.5);  // variance 1/12
  const MeanWithError m = block_average(series, 10);
  const double se = std::sqrt(1.0 / 12 / series.size());
  EXPECT_NEAR(m.mean, 3.0, 4 * se);
  // The block estimate of the error has a relative spread of about 1/sqrt(2 (blocks - 1)).
  EXPECT_GT(m.error, 0.4 * se);
  EXPECT_LT(m.error, 1.8 * se);
}

TEST(BlockAverage, CorrelatedSeriesGetsALargerError) {
  // A slow drift that one block average sees as correlated.
  std::vector<double> series(1000);
  for (std::size_t i = 0; i < series.size(); ++i) series[i] = std::sin(i * 0.01);
  const MeanWithError m = block_average(series, 10);
  EXPECT_GT(m.error, 0.05);
  EXPECT_EQ(block_average({2.0}, 10).error, 0.0);
  EXPECT_EQ(block_average({2.0}, 10).mean, 2.0);
}

TEST(SteadyStateRecorder, WindowAndDecimationKeepMeans) {
  SteadyStateRecorder full, halved(64);
  for (int i = 0; i < 1000; ++i) {
    Sample s;
    s.time = i;
    s.phi = i < 500 ? 0.5 : 0.6 + 0.001 * (i % 7);
    full.add(s);
    halved.add(s);
  }
  EXPECT_LT(halved.size(), 64u);
  const SteadyState a = full.average(500, 999);
  EXPECT_EQ(a.samples, 500);
  double expected = 0;
  for (int i = 500; i < 1000; ++i) expected += (0.6 + 0.001 * (i % 7)) / 500;
  EXPECT_NEAR(a["phi"].mean, expected, 1e-12);
  // Merged records average aligned pairs, so the late window's mean survives to within the
  // resolution at its edge.
  EXPECT_NEAR(halved.average(512, 999)["phi"].mean, expected, 2e-4);
  EXPECT_THROW(a["nonsense"], std::out_of_range);
}

}  // namespace
}  // namespace flowarrest
