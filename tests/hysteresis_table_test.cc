// Hysteresis as a critical value: mu_stop beside mu_start at the boundaries two campaigns share,
// their difference with the two half-widths in quadrature, and the command's refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "db/store.h"
#include "reports/hysteresis_table.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using db::CriticalValueRecord;

CriticalValueRecord mu_c(double mu_s, double value, double error, double low, double high,
                         const std::string& method = "outcome_model") {
  CriticalValueRecord r{mu_s, 1e-4, 2000, "mu_c", value, error, "", ""};
  r.method = method;
  r.low95 = low, r.high95 = high;
  return r;
}

TEST(HysteresisTable, DifferenceOfTheSharedBoundaries) {
  const std::vector<CriticalValueRecord> stop = {mu_c(0.3, 0.36, 0.01, 0.34, 0.38), mu_c(0.1, 0.29, 0.01, 0.27, 0.31),
                                                 mu_c(0.3, 0.37, 0.02, 0.33, 0.41, "bracket")};
  const std::vector<CriticalValueRecord> start = {mu_c(0.3, 0.40, 0.02, 0.36, 0.44)};
  const auto table = reports::build_hysteresis_table(stop, start, "outcome_model");
  ASSERT_EQ(table.rows.size(), 1u);  // mu_s = 0.1 has no mu_start
  const auto& row = table.rows.front();
  EXPECT_EQ(row.mu_s, 0.3);
  EXPECT_EQ(*row.stop.value, 0.36);   // the outcome model's, not the bracket's
  EXPECT_EQ(*row.start.value, 0.40);
  EXPECT_EQ(*row.difference, 0.40 - 0.36);  // mu_start - mu_stop
  EXPECT_DOUBLE_EQ(*row.error, std::sqrt(0.01 * 0.01 + 0.02 * 0.02));
  EXPECT_DOUBLE_EQ(*row.low95, (0.40 - 0.36) - 1.96 * *row.error);
  EXPECT_DOUBLE_EQ(*row.high95, (0.40 - 0.36) + 1.96 * *row.error);
  const std::string md = reports::render_hysteresis_markdown(table);
  EXPECT_NE(md.find("| 0.3 | 0.0001 | 2000 | 0.360 ± 0.010 | [0.34, 0.38] | 0.400 ± 0.020 | [0.36, 0.44] | 0.040 ± 0.022 |"),
            std::string::npos)
      << md;
  const std::string csv = reports::render_hysteresis_csv(table);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "mu_s,p_a,N,mu_stop,mu_stop_err,mu_stop_low95,mu_stop_high95,mu_start,mu_start_err,mu_start_low95,"
            "mu_start_high95,difference,difference_err,difference_low95,difference_high95");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), ','), 2 * 14);
}

TEST(HysteresisTable, UnmeasuredOrUnsharedBoundaries) {
  CriticalValueRecord unbracketed{0.3, 1e-4, 2000, "mu_c", std::nullopt, 0, "< 0.4", ""};
  unbracketed.method = "outcome_model";
  const auto table = reports::build_hysteresis_table({unbracketed}, {mu_c(0.3, 0.40, 0.02, 0.36, 0.44)}, "outcome_model");
  ASSERT_EQ(table.rows.size(), 1u);
  EXPECT_FALSE(table.rows.front().difference.has_value());
  EXPECT_NE(reports::render_hysteresis_markdown(table).find("| < 0.4 |"), std::string::npos);
  EXPECT_THROW(reports::build_hysteresis_table({mu_c(0.1, 0.29, 0.01, 0.27, 0.31)}, {mu_c(0.3, 0.4, 0.02, 0.36, 0.44)},
                                               "outcome_model"),
               std::invalid_argument);
  EXPECT_THROW(reports::build_hysteresis_table({}, {}, "median"), std::invalid_argument);
}

class HysteresisCli : public testing::CliScratchTest {
 protected:
  HysteresisCli() : CliScratchTest("hysteresis_cli") {
    db::Store store = db::Store::open(db());
    store.replace_critical_values(store.create_or_get_campaign("stop", "{}"), {mu_c(0.3, 0.36, 0.01, 0.34, 0.38)});
    store.replace_critical_values(store.create_or_get_campaign("start", "{}"), {mu_c(0.3, 0.40, 0.02, 0.36, 0.44)});
    store.create_or_get_campaign("empty", "{}");
  }
  std::string db() const { return (dir_ / "h.sqlite").string(); }
};

TEST_F(HysteresisCli, TablesAndRefusals) {
  const auto r = run_cli({"report", "hysteresis", "--db", db(), "--stop", "stop", "--start", "start"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("| 0.040 ± 0.022 |"), std::string::npos) << r.out;
  testing::expect_usage_error(run_cli({"report", "hysteresis", "--db", db(), "--stop", "stop", "--start", "nope"}),
                              {"nope"});
  testing::expect_usage_error(run_cli({"report", "hysteresis", "--db", db(), "--stop", "stop", "--start", "empty"}),
                              {"campaign 'empty': no critical values yet"});
  testing::expect_usage_error(run_cli({"report", "hysteresis", "--db", db(), "--stop", "stop"}), {"--start"});
  testing::expect_usage_error(
      run_cli({"report", "hysteresis", "--db", db(), "--stop", "stop", "--start", "start", "--format", "tex"}),
      {"--format"});
}

}  // namespace
}  // namespace flowarrest
