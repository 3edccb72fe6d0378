// What the database keeps of a run's time series: at most max_points rows, half evenly spaced and
// half geometrically from the start, with the signed shear strain integrated over every sample
// before thinning.
#include "campaign/run_results.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHeader = "step,time,phi,mu,p,gdot,I,Z,sxy,Axy,ac,Dxy\n";

// D_xy = cos(w t) over one period: the strain 2 D_xy integrated is 2 sin(w t) / w, positive,
// then negative: a reversal.
void write_oscillating_series(const fs::path& dir, int samples, double period) {
  std::ofstream out(dir / "timeseries.csv");
  out << kHeader;
  const double w = 2 * std::numbers::pi / period;
  for (int i = 0; i < samples; ++i) {
    const double t = period * i / (samples - 1);
    out << i << ',' << t << ",0.6,0.3,1e-4,0.01,0.001,5,-3e-5,-0.02,0.1," << std::cos(w * t) << '\n';
  }
}

TEST(RunResults, StrainIsTheSignedShearRateIntegratedOverEverySample) {
  const fs::path dir = testing::scratch_dir("run_results_strain");
  const int samples = 2001;
  const double period = 100.0, tc = 2.0;
  write_oscillating_series(dir, samples, period);
  const auto series = read_downsampled_timeseries(dir, tc, 100);
  ASSERT_LE(series.size(), 100u);
  const double w = 2 * std::numbers::pi / period, dt = period / (samples - 1);
  // The trapezoid's error over the series is below period * dt^2 * max|f''| / 12 = 2 w^2 dt^2 period / 12;
  // thinned first, it would be 21^2 times that.
  const double tolerance = 2 * w * w * dt * dt * period / 12;
  bool reversed = false;
  for (const auto& point : series) {
    const double t = point.time_tc * tc;
    EXPECT_NEAR(point.strain, 2 * std::sin(w * t) / w, tolerance) << "at t = " << t;
    reversed = reversed || point.strain < 0;
    EXPECT_DOUBLE_EQ(point.sxy, -3e-5);
    EXPECT_DOUBLE_EQ(point.axy, -0.02);
    EXPECT_DOUBLE_EQ(point.anisotropy, 0.1);
  }
  EXPECT_TRUE(reversed) << "the strain counts the reversed half negative";
}

// A run's start keeps every sample, its whole length stays covered, and a short run keeps all.
TEST(RunResults, ThinningKeepsTheStartWholeAndCoversTheRun) {
  const fs::path dir = testing::scratch_dir("run_results_thinning");
  const int samples = 4000;
  write_oscillating_series(dir, samples, 100.0);
  const auto series = read_downsampled_timeseries(dir, 1.0, 200);
  ASSERT_LE(series.size(), 200u);
  ASSERT_GE(series.size(), 150u) << "most of the budget is used";
  const double dt = 100.0 / (samples - 1);
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(series[i].time_tc, i * dt, dt / 4) << "sample " << i << " kept";
  double widest = 0;
  for (std::size_t k = 1; k < series.size(); ++k) {
    EXPECT_GT(series[k].time_tc, series[k - 1].time_tc) << "in time order";
    widest = std::max(widest, series[k].time_tc - series[k - 1].time_tc);
  }
  EXPECT_LE(widest, 100.0 / 100 + dt) << "no gap wider than the even spacing";
  EXPECT_GE(series.back().time_tc, 100.0 * (1 - 1.0 / 100) - dt) << "the run's end is covered";

  write_oscillating_series(dir, 150, 100.0);
  EXPECT_EQ(read_downsampled_timeseries(dir, 1.0, 200).size(), 150u);
}

// The columns every series has are required; the strain, shear and fabric are NaN (NULL in the
// database) in a series without them.
TEST(RunResults, ASeriesWithoutTheShearColumnsReadsNaNThere) {
  const fs::path dir = testing::scratch_dir("run_results_no_dxy");
  std::ofstream(dir / "timeseries.csv") << "step,time,phi,mu,p,gdot,I,Z\n0,0,0.6,0.3,1e-4,0,0,5\n1,1,0.6,0.3,1e-4,0,0,5\n";
  const auto series = read_downsampled_timeseries(dir, 1.0);
  ASSERT_EQ(series.size(), 2u);
  for (const auto& point : series) {
    EXPECT_TRUE(std::isnan(point.strain) && std::isnan(point.sxy) && std::isnan(point.axy) && std::isnan(point.anisotropy));
    EXPECT_EQ(point.z, 5);
  }
  std::ofstream(dir / "timeseries.csv") << "step,time,phi,mu,p,gdot,I\n0,0,0.6,0.3,1e-4,0,0\n";
  try {
    read_downsampled_timeseries(dir, 1.0);
    FAIL() << "no Z column";
  } catch (const RunResultError& e) {
    EXPECT_NE(std::string(e.what()).find("timeseries.csv: no column 'Z'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flowarrest
