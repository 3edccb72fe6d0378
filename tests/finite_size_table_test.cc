// The finite-size table: boundaries gathered from several campaigns by N, the limit fitted,
// sizes without an estimate named and left out, several pressures refused.
#include "reports/finite_size_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace flowarrest::reports {
namespace {

db::CriticalValueRecord record(std::int64_t n, const std::string& name, std::optional<double> value, double error,
                               double pressure = 1e-4, const std::string& method = "outcome_model") {
  db::CriticalValueRecord r;
  r.mu_s = 0.3, r.pressure = pressure, r.n = n, r.name = name, r.value = value, r.error = error, r.method = method;
  if (value) r.low95 = *value - 2 * error, r.high95 = *value + 2 * error;
  if (!value) r.bound = "> 0.45";
  return r;
}

// mu_c = 0.36 + 0.9 N^-1/2 exactly, at four sizes from two campaigns.
std::vector<SizeSource> sources() {
  auto mu = [](double n) { return 0.36 + 0.9 / std::sqrt(n); };
  SizeSource small{"sizes", {record(500, "mu_c", mu(500), 0.004), record(2000, "mu_c", mu(2000), 0.004),
                             record(8000, "mu_c", mu(8000), 0.004), record(500, "phi_c", 0.59, 0.001),
                             record(2000, "mu_c", 0.5, 0.004, 1e-4, "bracket")}};
  SizeSource paper{"paper-size", {record(10000, "mu_c", mu(10000), 0.004), record(10000, "phi_c", std::nullopt, 0)}};
  return {small, paper};
}

TEST(FiniteSizeTable, GathersTheSizesOfEveryCampaignAndFitsTheLimit) {
  FiniteSizeRequest request;
  request.mu_s = 0.3;
  const FiniteSizeTable t = build_finite_size_table(sources(), request);
  ASSERT_EQ(t.rows.size(), 2u);
  const FiniteSizeRow& mu = t.rows[0];
  EXPECT_EQ(mu.quantity, "mu_c");
  ASSERT_EQ(mu.points.size(), 4u);  // the bracket's record is another estimator's
  EXPECT_EQ(mu.points.back().n, 10000);
  EXPECT_EQ(mu.points.back().campaign, "paper-size");
  ASSERT_TRUE(mu.fit.has_value());
  EXPECT_NEAR(mu.fit.limit, 0.36, 1e-6);
  EXPECT_TRUE(mu.fit.interval95.contains(0.36));
  // phi_c: one size with a value, the other unbracketed, named and left out.
  const FiniteSizeRow& phi = t.rows[1];
  EXPECT_EQ(phi.points.size(), 1u);
  EXPECT_FALSE(phi.fit.has_value());
  ASSERT_EQ(phi.notes.size(), 2u);
  EXPECT_NE(phi.notes[0].find("N = 10000 (paper-size): > 0.45, left out"), std::string::npos) << phi.notes[0];
  const std::string md = render_finite_size_markdown(t);
  EXPECT_NE(md.find("| inf | limit |"), std::string::npos);
  const std::string csv = render_finite_size_csv(t);
  EXPECT_NE(csv.find("mu_c,limit,inf,,0.35999999"), std::string::npos) << csv;
}

TEST(FiniteSizeTable, RefusesSeveralPressuresUnlessOneIsChosenAndAMissingFriction) {
  auto s = sources();
  s[1].records.push_back(record(10000, "mu_c", 0.37, 0.004, 1e-5));
  FiniteSizeRequest request;
  request.mu_s = 0.3;
  EXPECT_THROW(build_finite_size_table(s, request), std::invalid_argument);
  request.pressure = 1e-5;
  const FiniteSizeTable t = build_finite_size_table(s, request);
  EXPECT_EQ(t.rows[0].points.size(), 1u);
  request.mu_s = 0.5;
  EXPECT_THROW(build_finite_size_table(s, request), std::invalid_argument);
  request.mu_s = 0.3, request.estimate = "median";
  EXPECT_THROW(build_finite_size_table(s, request), std::invalid_argument);
}

}  // namespace
}  // namespace flowarrest::reports
