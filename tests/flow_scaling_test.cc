// The flowing states' scaling laws (reports/flow_scaling.h): exact power laws are recovered,
// only flowing points of the boundary enter, and missing critical values say why.
#include "reports/flow_scaling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace flowarrest::reports {
namespace {

constexpr double kMuC = 0.3, kPhiC = 0.6;

void set(db::StatePoint& sp, const std::string& name, double mean) {
  for (std::size_t k = 0; k < db::kMeasuredNames.size(); ++k) {
    if (db::kMeasuredNames[k] == name) sp.measured[k] = {mean, 0.001};
  }
}

// A state point on the exact laws mu - mu_c = 0.5 I^0.4, phi_c - phi = 0.2 I^0.7 and
// a^c/Z = 0.1 mu^3.9 (with Z = 4).
db::StatePoint point(double mu_s, double inertial_number, const std::string& outcome) {
  db::StatePoint sp;
  sp.at = {mu_s, 0.5, 1e-4, 1000, 0};
  sp.outcome = outcome;
  sp.runs = sp.done = 2;
  sp.measured.assign(db::kMeasuredNames.size(), db::Measured{std::nan(""), 0});
  const double mu = kMuC + 0.5 * std::pow(inertial_number, 0.4);
  set(sp, "I", inertial_number);
  set(sp, "mu", mu);
  set(sp, "phi", kPhiC - 0.2 * std::pow(inertial_number, 0.7));
  set(sp, "Z", 4);
  set(sp, "ac", 4 * 0.1 * std::pow(mu, 3.9));
  return sp;
}

db::CriticalValueRecord record(double mu_s, const std::string& name, std::optional<double> value) {
  return {.mu_s = mu_s, .pressure = 1e-4, .n = 1000, .name = name, .value = value, .error = 0.01,
          .bound = value ? "" : "unbracketed", .note = ""};
}

TEST(FlowScaling, RecoversExactPowerLawsFromFlowingPointsOnly) {
  std::vector<db::StatePoint> points;
  for (double I : {1e-3, 3e-3, 1e-2, 3e-2}) points.push_back(point(0.3, I, "flow"));
  // Off-law points that must not enter: mixed, arrested, and another boundary.
  points.push_back(point(0.3, 0.5, "mixed"));
  points.push_back(point(0.3, 0.7, "arrest"));
  points.push_back(point(0.1, 0.9, "flow"));
  for (std::size_t k = 4; k < points.size(); ++k) set(points[k], "mu", 5.0);
  const auto table = build_critical_table({record(0.3, "mu_c", kMuC), record(0.3, "phi_c", kPhiC)});

  const auto scalings = flow_scalings(points, table);
  ASSERT_EQ(scalings.size(), 1u);
  const FlowScaling& s = scalings[0];
  EXPECT_EQ(s.flowing_points, 4);
  const std::pair<const ScalingSeries*, double> expected[] = {{&s.alpha, 0.4}, {&s.beta, 0.7}, {&s.xi, 3.9}};
  for (const auto& [series, exponent] : expected) {
    ASSERT_TRUE(series->fit.fit) << series->fit.why_not;
    EXPECT_NEAR(series->fit.fit->exponent, exponent, 1e-9);
    EXPECT_EQ(series->fit.fit->points, 4);
  }
  EXPECT_NEAR(s.alpha.fit.fit->amplitude, 0.5, 1e-9);
  EXPECT_NEAR(s.beta.fit.fit->amplitude, 0.2, 1e-9);
  EXPECT_NEAR(s.xi.fit.fit->amplitude, 0.1, 1e-9);
}

TEST(FlowScaling, UnbracketedCriticalValuesSayWhy) {
  std::vector<db::StatePoint> points;
  for (double I : {1e-3, 1e-2, 1e-1}) points.push_back(point(0.3, I, "flow"));
  const auto table = build_critical_table({record(0.3, "mu_c", std::nullopt), record(0.3, "phi_c", kPhiC)});
  const auto s = flow_scalings(points, table).at(0);
  EXPECT_FALSE(s.alpha.fit.fit);
  EXPECT_EQ(s.alpha.fit.why_not, "mu_c not bracketed");
  EXPECT_TRUE(s.beta.fit.fit);
  EXPECT_TRUE(s.xi.fit.fit);
  EXPECT_EQ(display(s.alpha.fit), "not fitted: mu_c not bracketed");
}

TEST(FlowScaling, AnotherCampaignsCriticalValuesServeTheFitsWhereItHasTheBoundary) {
  std::vector<db::StatePoint> points;
  for (double I : {1e-3, 1e-2, 1e-1}) {
    points.push_back(point(0.3, I, "flow"));
    points.push_back(point(0.1, I, "flow"));
  }
  // The campaign's own run is too short to bracket mu_c at mu_s = 0.3 and brackets it wrongly
  // at 0.1; the longer campaign has only mu_s = 0.3.
  const auto own = build_critical_table({record(0.3, "mu_c", std::nullopt), record(0.3, "phi_c", std::nullopt),
                                         record(0.1, "mu_c", kMuC - 0.01), record(0.1, "phi_c", kPhiC + 0.01)});
  const auto longer = build_critical_table({record(0.3, "mu_c", kMuC), record(0.3, "phi_c", kPhiC)});
  const auto scalings = flow_scalings(points, own, FitCritical{&longer, "longer"});
  ASSERT_EQ(scalings.size(), 2u);
  const FlowScaling& borrowed = scalings[0].mu_s == 0.3 ? scalings[0] : scalings[1];
  const FlowScaling& kept = scalings[0].mu_s == 0.3 ? scalings[1] : scalings[0];
  EXPECT_EQ(borrowed.critical_from, "longer");
  ASSERT_TRUE(borrowed.alpha.fit.fit) << borrowed.alpha.fit.why_not;
  ASSERT_TRUE(borrowed.beta.fit.fit) << borrowed.beta.fit.why_not;
  EXPECT_NEAR(borrowed.alpha.fit.fit->exponent, 0.4, 1e-9);
  EXPECT_NEAR(borrowed.beta.fit.fit->exponent, 0.7, 1e-9);
  EXPECT_EQ(kept.critical_from, "");
  ASSERT_TRUE(kept.alpha.fit.fit);
  EXPECT_NEAR(kept.alpha.y.front(), 0.5 * std::pow(1e-3, 0.4) + 0.01, 1e-12) << "its own mu_c";
  const std::string md = render_flow_scaling_markdown(scalings);
  EXPECT_NE(md.find("| campaign longer |"), std::string::npos) << md;
  EXPECT_NE(md.find("| this campaign |"), std::string::npos) << md;
  const std::string csv = render_flow_scaling_csv(scalings);
  EXPECT_NE(csv.find(",longer\n"), std::string::npos) << csv;
}

TEST(FlowScaling, NoFlowingPointsIsSaidForEveryLaw) {
  const std::vector<db::StatePoint> points{point(0.3, 1e-3, "arrest")};
  const auto table = build_critical_table({record(0.3, "mu_c", kMuC), record(0.3, "phi_c", kPhiC)});
  const auto s = flow_scalings(points, table).at(0);
  for (const auto* series : {&s.alpha, &s.beta, &s.xi}) EXPECT_EQ(series->fit.why_not, "no flowing state points");
}

TEST(FlowScaling, TablesShowEachLawAndParseBack) {
  std::vector<db::StatePoint> points;
  for (double I : {1e-3, 1e-2, 1e-1}) points.push_back(point(0.3, I, "flow"));
  const auto table = build_critical_table({record(0.3, "mu_c", kMuC), record(0.3, "phi_c", std::nullopt)});
  const auto scalings = flow_scalings(points, table);
  const std::string md = render_flow_scaling_markdown(scalings);
  EXPECT_NE(md.find("alpha: mu - mu_c ~ I^alpha"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.3 | 0.0001 | 1000 | 3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("not fitted: phi_c not bracketed"), std::string::npos) << md;
  const std::string csv = render_flow_scaling_csv(scalings);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "mu_s,p_a,N,flowing_points,alpha,alpha_err,alpha_amplitude,alpha_points,alpha_why_not,beta,beta_err,"
            "beta_amplitude,beta_points,beta_why_not,xi,xi_err,xi_amplitude,xi_points,xi_why_not,critical_from");
  const std::string row = csv.substr(header.size() + 1);
  EXPECT_EQ(std::stod(row.substr(row.find(",3,") + 3)), scalings[0].alpha.fit.fit->exponent);
  EXPECT_NE(row.find(",,,,,phi_c not bracketed,"), std::string::npos) << row;
  EXPECT_TRUE(row.ends_with(",\n")) << "its own critical values: critical_from empty; " << row;
}

}  // namespace
}  // namespace flowarrest::reports
