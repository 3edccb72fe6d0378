#include "analysis/bracket.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "analysis/state_point_groups.h"

namespace flowarrest::analysis {
namespace {

struct Observed {
  double mu, mu_error, phi, phi_error, z, z_error, ac, ac_error;
};

db::StatePoint state_point(double stress_ratio, const std::string& outcome, const Observed& o,
                           double mu_s = 0.3, double pressure = 1e-5, std::int64_t n = 1000) {
  db::StatePoint point;
  point.at = {.mu_s = mu_s, .stress_ratio = stress_ratio, .pressure = pressure, .n = n, .seed = 0};
  point.outcome = outcome;
  point.runs = point.done = 3;
  point.arrested = outcome == "arrest" ? 3 : outcome == "mixed" ? 1 : 0;
  point.flowing = point.done - point.arrested;
  point.measured.resize(db::kMeasuredNames.size());
  point.measured[measured_index("mu")] = {o.mu, o.mu_error};
  point.measured[measured_index("phi")] = {o.phi, o.phi_error};
  point.measured[measured_index("Z")] = {o.z, o.z_error};
  point.measured[measured_index("ac")] = {o.ac, o.ac_error};
  return point;
}

db::StatePoint arrested_at(double stress_ratio, double mu_s = 0.3) {
  return state_point(stress_ratio, "arrest", {stress_ratio, 0.001, 0.59, 0.001, 4.0, 0.05, 0.4, 0.02}, mu_s);
}

db::StatePoint flowing_at(double stress_ratio, double mu_s = 0.3) {
  return state_point(stress_ratio, "flow", {stress_ratio + 0.01, 0.002, 0.58, 0.002, 3.8, 0.04, 0.5, 0.03}, mu_s);
}

db::StatePoint pending_at(double stress_ratio) {
  db::StatePoint point;
  point.at = {.mu_s = 0.3, .stress_ratio = stress_ratio, .pressure = 1e-5, .n = 1000, .seed = 0};
  point.outcome = "pending";
  point.runs = 3;
  return point;
}

const db::CriticalValueRecord& record(const std::vector<db::CriticalValueRecord>& records, const std::string& name,
                                      double mu_s = 0.3) {
  for (const auto& r : records) {
    if (r.name == name && r.mu_s == mu_s) return r;
  }
  throw std::runtime_error("no record " + name);
}

double bracket_error(double a, double a_error, double f, double f_error) {
  const double half = (f - a) / 2;
  return std::sqrt(half * half + (a_error * a_error + f_error * f_error) / 4);
}

TEST(CriticalValues, CleanBracketGivesMidpointsWithQuadratureErrors) {
  const std::vector<db::StatePoint> points{
      state_point(0.0, "arrest", {0.001, 0.0005, 0.600, 0.001, 4.10, 0.03, 0.05, 0.01}),
      state_point(0.2, "arrest", {0.199, 0.002, 0.595, 0.002, 4.00, 0.05, 0.30, 0.02}),
      state_point(0.3, "arrest", {0.298, 0.003, 0.592, 0.001, 3.95, 0.04, 0.42, 0.03}),
      state_point(0.4, "flow", {0.420, 0.004, 0.580, 0.003, 3.80, 0.06, 0.50, 0.04}),
      state_point(0.6, "flow", {0.610, 0.005, 0.560, 0.002, 3.50, 0.05, 0.60, 0.02}),
  };
  const auto records = estimate_critical_values(points);

  const auto& mu_c = record(records, "mu_c");
  ASSERT_TRUE(mu_c.value);
  EXPECT_DOUBLE_EQ(*mu_c.value, (0.298 + 0.420) / 2);
  EXPECT_DOUBLE_EQ(mu_c.error, bracket_error(0.298, 0.003, 0.420, 0.004));
  EXPECT_EQ(mu_c.bound, "");
  EXPECT_EQ(mu_c.note, "");
  EXPECT_EQ(mu_c.pressure, 1e-5);
  EXPECT_EQ(mu_c.n, 1000);

  const auto& phi_c = record(records, "phi_c");
  EXPECT_DOUBLE_EQ(*phi_c.value, (0.592 + 0.580) / 2);
  EXPECT_DOUBLE_EQ(phi_c.error, bracket_error(0.592, 0.001, 0.580, 0.003));
  const auto& z_c = record(records, "Z_c");
  EXPECT_DOUBLE_EQ(*z_c.value, (3.95 + 3.80) / 2);
  EXPECT_DOUBLE_EQ(z_c.error, bracket_error(3.95, 0.04, 3.80, 0.06));
  const auto& ac_c = record(records, "ac_c");
  EXPECT_DOUBLE_EQ(*ac_c.value, (0.42 + 0.50) / 2);
  EXPECT_DOUBLE_EQ(ac_c.error, bracket_error(0.42, 0.03, 0.50, 0.04));

  EXPECT_DOUBLE_EQ(*record(records, "phi_J").value, 0.600);
  EXPECT_DOUBLE_EQ(record(records, "phi_J").error, 0.001);
  EXPECT_DOUBLE_EQ(*record(records, "Z_J").value, 4.10);
  EXPECT_DOUBLE_EQ(record(records, "Z_J").error, 0.03);

  EXPECT_DOUBLE_EQ(*record(records, "bracket_low").value, 0.3);
  EXPECT_DOUBLE_EQ(*record(records, "bracket_high").value, 0.4);
  EXPECT_DOUBLE_EQ(*record(records, "bracket_width").value, 0.420 - 0.298);
  EXPECT_DOUBLE_EQ(record(records, "bracket_width").error, std::hypot(0.003, 0.004));
  EXPECT_EQ(*record(records, "state_points").value, 5);
  EXPECT_EQ(*record(records, "runs").value, 15);
}

TEST(CriticalValues, BracketSidesFollowMeasuredMuNotAppliedRatio) {
  // The arrested point at the larger applied ratio creeps at a smaller measured mu.
  const std::vector<db::StatePoint> points{
      state_point(0.30, "arrest", {0.31, 0, 0.59, 0, 4, 0, 0.4, 0}),
      state_point(0.32, "arrest", {0.305, 0, 0.59, 0, 4, 0, 0.4, 0}),
      state_point(0.40, "flow", {0.45, 0, 0.58, 0, 3.8, 0, 0.5, 0}),
      state_point(0.36, "flow", {0.37, 0, 0.58, 0, 3.8, 0, 0.5, 0}),
  };
  const auto records = estimate_critical_values(points);
  EXPECT_NEAR(*record(records, "mu_c").value, 0.34, 1e-12);
  EXPECT_NEAR(record(records, "mu_c").error, 0.03, 1e-12);
  EXPECT_DOUBLE_EQ(*record(records, "bracket_low").value, 0.30);
  EXPECT_DOUBLE_EQ(*record(records, "bracket_high").value, 0.36);
}

TEST(CriticalValues, MixedPointsAreNotSidesButAreCounted) {
  const std::vector<db::StatePoint> points{
      arrested_at(0.30),
      state_point(0.32, "mixed", {0.9, 0, 0.1, 0, 1, 0, 0.1, 0}),
      state_point(0.34, "mixed", {0.0, 0, 0.9, 0, 9, 0, 0.9, 0}),
      flowing_at(0.36),
      state_point(0.50, "mixed", {0.5, 0, 0.5, 0, 5, 0, 0.5, 0}),
  };
  const auto records = estimate_critical_values(points);
  const auto& mu_c = record(records, "mu_c");
  EXPECT_NEAR(*mu_c.value, (0.30 + 0.37) / 2, 1e-12);
  EXPECT_EQ(mu_c.note, "2 mixed state points inside; 1 mixed state point outside the bracket");
  EXPECT_EQ(record(records, "phi_c").note, mu_c.note);
  EXPECT_EQ(*record(records, "state_points").value, 5);
}

TEST(CriticalValues, AllArrestedIsUnbracketedAbove) {
  const std::vector<db::StatePoint> points{arrested_at(0.0), arrested_at(0.2), arrested_at(0.45)};
  const auto records = estimate_critical_values(points);
  const auto& mu_c = record(records, "mu_c");
  EXPECT_FALSE(mu_c.value);
  EXPECT_EQ(mu_c.bound, "> 0.45");
  for (const std::string name : {"phi_c", "Z_c", "ac_c", "bracket_width"}) {
    EXPECT_FALSE(record(records, name).value) << name;
    EXPECT_EQ(record(records, name).bound, "unbracketed (no flowing state point)") << name;
  }
  EXPECT_EQ(record(records, "phi_c").note, "arrested side: phi = 0.59 +/- 0.001 at tau_a/p_a = 0.45");
  EXPECT_DOUBLE_EQ(*record(records, "bracket_low").value, 0.45);
  EXPECT_FALSE(record(records, "bracket_high").value);
  EXPECT_TRUE(record(records, "phi_J").value);
}

TEST(CriticalValues, AllFlowingIsUnbracketedBelow) {
  const std::vector<db::StatePoint> points{flowing_at(0.11), flowing_at(0.3), flowing_at(0.5)};
  const auto records = estimate_critical_values(points);
  const auto& mu_c = record(records, "mu_c");
  EXPECT_FALSE(mu_c.value);
  EXPECT_EQ(mu_c.bound, "< 0.12");
  for (const std::string name : {"phi_c", "Z_c", "ac_c", "bracket_width", "bracket_low"}) {
    EXPECT_FALSE(record(records, name).value) << name;
  }
  EXPECT_EQ(record(records, "Z_c").bound, "unbracketed (no arrested state point)");
  EXPECT_DOUBLE_EQ(*record(records, "bracket_high").value, 0.11);
}

TEST(CriticalValues, OnlyMixedPointsGiveNoBound) {
  const std::vector<db::StatePoint> points{state_point(0.3, "mixed", {0.3, 0, 0.59, 0, 4, 0, 0.4, 0})};
  const auto records = estimate_critical_values(points);
  EXPECT_FALSE(record(records, "mu_c").value);
  EXPECT_EQ(record(records, "mu_c").bound, "unbracketed (no arrested or flowing state point)");
  EXPECT_EQ(record(records, "mu_c").note, "1 mixed state point");
}

TEST(CriticalValues, JammingValuesNeedAnArrestedUnshearedPoint) {
  const auto without_unsheared = estimate_critical_values({arrested_at(0.1), flowing_at(0.4)});
  for (const std::string name : {"phi_J", "Z_J"}) {
    EXPECT_FALSE(record(without_unsheared, name).value);
    EXPECT_EQ(record(without_unsheared, name).bound, "no arrested tau_a = 0 state point");
  }
  const auto with_flowing_unsheared = estimate_critical_values({flowing_at(0.0), flowing_at(0.4)});
  EXPECT_FALSE(record(with_flowing_unsheared, "phi_J").value);
  EXPECT_EQ(record(with_flowing_unsheared, "phi_J").note, "the tau_a = 0 state point is flow");
}

TEST(CriticalValues, InvertedBracketIsReportedWithANote) {
  const std::vector<db::StatePoint> points{
      state_point(0.30, "arrest", {0.36, 0, 0.59, 0, 4, 0, 0.4, 0}),
      state_point(0.34, "flow", {0.35, 0, 0.58, 0, 3.8, 0, 0.5, 0}),
  };
  const auto records = estimate_critical_values(points);
  const auto& mu_c = record(records, "mu_c");
  EXPECT_NEAR(*mu_c.value, 0.355, 1e-12);
  EXPECT_EQ(mu_c.note, "bracket inverted: arrested mu 0.36 > flowing mu 0.35");
}

TEST(CriticalValues, PendingPointsAreLeftOut) {
  const std::vector<db::StatePoint> points{arrested_at(0.2), pending_at(0.3), flowing_at(0.4), pending_at(0.0)};
  const auto records = estimate_critical_values(points);
  EXPECT_NEAR(*record(records, "mu_c").value, (0.2 + 0.41) / 2, 1e-12);
  EXPECT_FALSE(record(records, "phi_J").value);
  EXPECT_EQ(*record(records, "state_points").value, 2);
  EXPECT_EQ(*record(records, "runs").value, 6);
  EXPECT_EQ(record(records, "state_points").note, "2 pending state points not counted");
}

// A blown-apart packing reads phi ~ 1e-6: were its point a side, phi_c would be halved.
TEST(CriticalValues, PointsWhoseRunsAllFailedAreNoSideAndAreCounted) {
  db::StatePoint blown_apart = state_point(0.35, "failed", {0.6, 0.1, 1e-6, 0, 0, 0, 0, 0});
  blown_apart.flowing = 0;
  blown_apart.failed = 3;
  const std::vector<db::StatePoint> points{arrested_at(0.2), blown_apart, flowing_at(0.5)};
  const auto records = estimate_critical_values(points);
  EXPECT_NEAR(*record(records, "mu_c").value, (0.2 + 0.51) / 2, 1e-12);
  EXPECT_NEAR(*record(records, "phi_c").value, (0.59 + 0.58) / 2, 1e-12);
  EXPECT_EQ(*record(records, "state_points").value, 2);
  EXPECT_EQ(*record(records, "runs").value, 6);
  EXPECT_EQ(record(records, "runs").note, "1 state point whose runs all failed not counted");
}

TEST(CriticalValues, EachBoundaryIsEstimatedOnItsOwn) {
  const std::vector<db::StatePoint> points{arrested_at(0.05, 0.0), flowing_at(0.15, 0.0), arrested_at(0.3),
                                           flowing_at(0.4)};
  const auto records = estimate_critical_values(points);
  EXPECT_NEAR(*record(records, "mu_c", 0.0).value, (0.05 + 0.16) / 2, 1e-12);
  EXPECT_NEAR(*record(records, "mu_c", 0.3).value, (0.3 + 0.41) / 2, 1e-12);
}

TEST(CriticalValues, NoValueWithoutBound) {
  const auto records = estimate_critical_values({arrested_at(0.2), pending_at(0.3)});
  for (const auto& r : records) {
    if (!r.value) {
      EXPECT_FALSE(r.bound.empty()) << r.name;
    }
  }
}

std::vector<db::StatePoint> diverging_arrest_times(const std::vector<double>& stress_ratios) {
  std::vector<db::StatePoint> points{flowing_at(0.4)};
  for (double r : stress_ratios) {
    points.push_back(arrested_at(r));
    points.back().mean_t_arrest_tc = 50 * std::pow(0.34 - r, -1.5);
  }
  return points;
}

TEST(CriticalValues, ArrestTimeDivergenceRecoversMuCAndExponent) {
  const auto records = estimate_critical_values(diverging_arrest_times({0.1, 0.15, 0.2, 0.25, 0.3}));
  const auto& mu_c = record(records, "mu_c_fit");
  ASSERT_TRUE(mu_c.value) << mu_c.note;
  EXPECT_NEAR(*mu_c.value, 0.34, 1e-3);
  const auto& beta = record(records, "t_arrest_exponent");
  ASSERT_TRUE(beta.value);
  EXPECT_NEAR(*beta.value, 1.5, 1e-3);
  const auto& amplitude = record(records, "t_arrest_amplitude");
  ASSERT_TRUE(amplitude.value);
  EXPECT_NEAR(*amplitude.value, 50, 50 * 1e-2);
}

TEST(CriticalValues, ArrestTimeDivergenceErrorCoversTheTruthWithNoise) {
  const std::vector<double> ratios{0.1, 0.15, 0.2, 0.25, 0.3, 0.32};
  const std::vector<double> noise{1.05, 0.97, 1.02, 0.95, 1.04, 0.98};
  std::vector<double> times;
  for (std::size_t i = 0; i < ratios.size(); ++i) times.push_back(50 * std::pow(0.34 - ratios[i], -1.5) * noise[i]);
  const auto result = fit_arrest_time_divergence(ratios, times);
  ASSERT_TRUE(result.fit) << result.why_not;
  EXPECT_GT(result.fit->mu_c_error, 0);
  EXPECT_LT(result.fit->mu_c_error, 0.05);
  EXPECT_LT(std::abs(result.fit->mu_c - 0.34), 3 * result.fit->mu_c_error);
  EXPECT_GT(result.fit->beta_error, 0);
  EXPECT_EQ(result.fit->degrees_of_freedom, 3);
}

TEST(CriticalValues, ArrestTimeDivergenceNeedsThreePoints) {
  const auto records = estimate_critical_values(diverging_arrest_times({0.2, 0.3}));
  const auto& mu_c = record(records, "mu_c_fit");
  EXPECT_FALSE(mu_c.value);
  EXPECT_EQ(mu_c.bound, "not fitted");
  EXPECT_NE(mu_c.note.find("needs at least 3 arrested points with arrest times"), std::string::npos) << mu_c.note;
  EXPECT_FALSE(record(records, "t_arrest_exponent").value);
  EXPECT_FALSE(record(records, "t_arrest_amplitude").value);

  // The tau_a = 0 point has no distance to a divergence worth fitting.
  EXPECT_FALSE(fit_arrest_time_divergence({0.0, 0.2, 0.3}, {10, 20, 30}).fit);
}

TEST(CriticalValues, ArrestTimeDivergenceRefusesShrinkingTimes) {
  const auto result = fit_arrest_time_divergence({0.1, 0.2, 0.3, 0.35}, {400, 200, 100, 60});
  EXPECT_FALSE(result.fit);
  EXPECT_FALSE(result.why_not.empty());
}

}  // namespace
}  // namespace flowarrest::analysis
