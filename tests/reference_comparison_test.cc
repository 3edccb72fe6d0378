// Published values (reports/reference_values.h) and the verdicts against them
// (reports/reference_comparison.h), and `flowarrest report compare`.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"
#include "reports/critical_table.h"
#include "reports/reference_comparison.h"
#include "reports/reference_values.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using reports::Verdict;

TEST(ReferenceValues, StatedValuesKeepTheirErrorOrTheirRounding) {
  const auto with_error = reports::parse_stated("0.34 ± 0.01");
  EXPECT_DOUBLE_EQ(with_error.value, 0.34);
  EXPECT_DOUBLE_EQ(with_error.error, 0.01);
  EXPECT_FALSE(with_error.error_is_rounding);
  const auto rounded = reports::parse_stated("0.64");
  EXPECT_DOUBLE_EQ(rounded.value, 0.64);
  EXPECT_DOUBLE_EQ(rounded.error, 0.005);
  EXPECT_TRUE(rounded.error_is_rounding);
  EXPECT_DOUBLE_EQ(reports::parse_stated("4.0").error, 0.05) << "a printed trailing zero is a digit";
  EXPECT_DOUBLE_EQ(reports::parse_stated("6").error, 0.5);
  EXPECT_DOUBLE_EQ(reports::parse_stated("0.1 +- 0.02").error, 0.02);
  for (const char* bad : {"", "about 0.3", "0.3 ±", "± 0.1", "0.3 ± -0.1", "0.3 ± 0", "1e-3", "0.3.4"}) {
    EXPECT_THROW(reports::parse_stated(bad), std::invalid_argument) << bad;
  }
}

TEST(ReferenceValues, ThePapersFileReadsWithEveryValueOfTheIssuesTable) {
  const auto set = reports::read_reference_values(std::string(FLOWARREST_SOURCE_DIR) + "/configs/paper_values.json");
  EXPECT_FALSE(set.source.empty());
  const auto find = [&](const std::string& q, double mu_s) -> const reports::ReferenceValue* {
    for (const auto& v : set.values) {
      if (v.quantity == q && v.mu_s == mu_s) return &v;
    }
    return nullptr;
  };
  struct Expected {
    const char* quantity;
    double mu_s, value, error;
  };
  for (const Expected& e : {Expected{"mu_c", 0, 0.10, 0.02}, {"mu_c", 0.3, 0.34, 0.01}, {"phi_c", 0, 0.64, 0.005},
                            {"phi_c", 0.3, 0.59, 0.005}, {"Z_J", 0, 5.94, 0.005}, {"Z_J", 0.3, 4.01, 0.005},
                            {"Z_c", 0, 5.6, 0.34}, {"Z_c", 0.3, 3.88, 0.33}, {"ac_c", 0, 0.14, 0.03},
                            {"ac_c", 0.3, 0.48, 0.08}}) {
    const auto* v = find(e.quantity, e.mu_s);
    ASSERT_NE(v, nullptr) << e.quantity << " at " << e.mu_s;
    EXPECT_DOUBLE_EQ(v->value, e.value) << e.quantity;
    EXPECT_DOUBLE_EQ(v->error, e.error) << e.quantity;
  }
}

TEST(ReferenceValues, BadFilesNameTheFieldAtFault) {
  struct Case {
    const char* text;
    const char* fragment;
  };
  const Case cases[] = {
      {"[1]", "ref.json: not a JSON object"},
      {R"({"values": [{"quantity": "mu_c", "mu_s": 0, "stated": "0.1"}]})", "ref.json: source:"},
      {R"({"source": "s", "values": []})", "ref.json: values:"},
      {R"({"source": "s", "values": [{"quantity": "mu_k", "mu_s": 0, "stated": "0.1"}]})", "values[0].quantity: unknown"},
      {R"({"source": "s", "values": [{"quantity": "mu_c", "mu_s": -1, "stated": "0.1"}]})", "values[0].mu_s"},
      {R"({"source": "s", "values": [{"quantity": "mu_c", "mu_s": 0, "stated": 0.1}]})", "values[0].stated"},
      {R"({"source": "s", "values": [{"quantity": "mu_c", "mu_s": 0, "stated": "0.1 ± x"}]})", "values[0].stated"},
      {R"({"source": "s", "values": [{"quantity": "mu_c", "mu_s": 0, "stated": "0.1", "p": 1}]})", "values[0].p: unknown"},
      {R"({"source": "s", "values": [{"quantity": "mu_c", "mu_s": 0, "stated": "0.1"},
                                     {"quantity": "mu_c", "mu_s": 0, "stated": "0.2"}]})", "values[1]: a second value"},
  };
  for (const auto& c : cases) {
    try {
      reports::parse_reference_values(c.text, "ref.json");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const reports::ReferenceError& e) {
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
}

db::CriticalValueRecord record(double mu_s, const char* name, std::optional<double> value, double error,
                               const char* bound = "") {
  return db::CriticalValueRecord{mu_s, 1e-4, 2000, name, value, error, bound, ""};
}

reports::ReferenceSet reference(const std::string& values) {
  return reports::parse_reference_values(R"({"source": "the paper", "values": [)" + values + "]}", "ref.json");
}

TEST(ReferenceComparison, AgreesExactlyWhenTheErrorBarsOverlap) {
  // mu_c 0.30 ± 0.03 against 0.34 ± 0.01: the bars just touch (0.04 = 0.03 + 0.01) and agree;
  // phi_c 0.60 ± 0.004 against 0.59 (± 0.005 rounding): 0.01 > 0.009, differs.
  const auto table = reports::build_critical_table(
      {record(0.3, "mu_c", 0.30, 0.03), record(0.3, "phi_c", 0.60, 0.004), record(0.3, "Z_c", std::nullopt, 0, "> 4")});
  const auto rows = reports::compare_with_reference(
      reference(R"({"quantity": "mu_c", "mu_s": 0.3, "stated": "0.34 ± 0.01"},
                   {"quantity": "phi_c", "mu_s": 0.3, "stated": "0.59"},
                   {"quantity": "Z_c", "mu_s": 0.3, "stated": "3.88 ± 0.33"},
                   {"quantity": "mu_c", "mu_s": 0.0, "stated": "0.1 ± 0.02"})"),
      table, {});
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].verdict, Verdict::kAgrees);
  EXPECT_NEAR(rows[0].gap_in_error_bars, 1.0, 1e-12);
  EXPECT_EQ(rows[1].verdict, Verdict::kDiffers);
  EXPECT_NEAR(rows[1].gap_in_error_bars, 0.01 / 0.009, 1e-12);
  EXPECT_EQ(rows[2].verdict, Verdict::kNotMeasured) << "a bound is never judged as a number";
  EXPECT_EQ(rows[2].measured_display, "> 4");
  EXPECT_EQ(rows[3].verdict, Verdict::kNotMeasured);
  EXPECT_FALSE(rows[3].pressure) << "no boundary at mu_s = 0";
  const std::string md = reports::render_comparison_markdown(reference(R"({"quantity": "mu_c", "mu_s": 0, "stated": "1"})"), rows);
  EXPECT_NE(md.find("| mu_c | 0.3 | 0.0001 | 2000 | 0.34 ± 0.01 | 0.300 ± 0.030 | agrees (1.00 of the error bars) |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("0.59 (± 0.005, its rounding)"), std::string::npos) << md;
  EXPECT_NE(md.find("not measured: no boundary at this mu_s"), std::string::npos) << md;
  EXPECT_NE(md.find("1 of 2 measured values agree"), std::string::npos) << md;
  const std::string csv = reports::render_comparison_csv(rows);
  EXPECT_NE(csv.find("mu_c,0.29999999999999999,0.0001,2000,0.34000000000000002,0.01,false,0.29999999999999999,"
                     "0.029999999999999999,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",agrees\n"), std::string::npos);
  EXPECT_NE(csv.find(",differs\n"), std::string::npos);
}

TEST(ReferenceComparison, ExponentsComeFromTheFlowingStateFitsWithThreePointsOrMore) {
  const auto table = reports::build_critical_table({record(0.0, "mu_c", 0.1, 0.01)});
  reports::FlowScaling scaling;
  scaling.mu_s = 0;
  scaling.pressure = 1e-4;
  scaling.n = 2000;
  scaling.xi.fit.fit = analysis::PowerLaw{.amplitude = 1, .exponent = 3.6, .exponent_error = 0.1, .points = 4};
  scaling.alpha.fit.fit = analysis::PowerLaw{.amplitude = 1, .exponent = 0.5, .exponent_error = 0, .points = 2};
  const auto rows = reports::compare_with_reference(
      reference(R"({"quantity": "xi", "mu_s": 0, "stated": "3.8"}, {"quantity": "alpha", "mu_s": 0, "stated": "0.5"})"),
      table, {scaling});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].verdict, Verdict::kDiffers) << "0.2 apart, bars 0.1 + 0.05";
  EXPECT_DOUBLE_EQ(*rows[0].measured, 3.6);
  EXPECT_EQ(rows[1].verdict, Verdict::kNotMeasured) << "two points give no error to judge with";
  EXPECT_EQ(rows[1].why_not_measured, "fitted on 2 points, without an error to judge by");
}

class ReportCompare : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir("report_compare");
    db_ = (dir_ / "results.sqlite").string();
    db::Store store = db::Store::open(db_);
    const auto id = store.create_or_get_campaign("sweep", "{}");
    store.replace_critical_values(id, {record(0.3, "mu_c", 0.36, 0.02), record(0.3, "phi_c", 0.583, 0.001)});
    testing::write_text(dir_ / "ref.json", R"({"source": "the paper", "values": [
        {"quantity": "mu_c", "mu_s": 0.3, "stated": "0.34 ± 0.01"}, {"quantity": "phi_c", "mu_s": 0.3, "stated": "0.59"}]})");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string db_;
};

TEST_F(ReportCompare, CliPrintsTheVerdicts) {
  const auto r = testing::run_shell(
      testing::flowarrest_command({"report", "compare", "--db", db_, "--reference", (dir_ / "ref.json").string()}), dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("| mu_c | 0.3 | 0.0001 | 2000 | 0.34 ± 0.01 | 0.360 ± 0.020 | agrees (0.67 of the error bars) |"),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| phi_c | 0.3 |"), std::string::npos);
  EXPECT_NE(r.out.find("differs"), std::string::npos);
  const auto csv = testing::run_shell(
      testing::flowarrest_command({"report", "compare", "--db", db_, "--reference", (dir_ / "ref.json").string(),
                                   "--format", "csv", "--out", (dir_ / "c.csv").string()}), dir_);
  ASSERT_EQ(csv.status, 0) << csv.err;
  EXPECT_EQ(csv.out, "");
  EXPECT_NE(testing::read_text(dir_ / "c.csv").find(",differs\n"), std::string::npos);
}

TEST_F(ReportCompare, CliBadInputsGiveOneLineAndStatusTwo) {
  testing::write_text(dir_ / "bad.json", R"({"source": "s", "values": [{"quantity": "mu", "mu_s": 0, "stated": "1"}]})");
  const std::string ref = (dir_ / "ref.json").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--db", db_, "--reference", (dir_ / "bad.json").string()}, "bad.json: values[0].quantity"},
      {{"--db", db_, "--reference", (dir_ / "none.json").string()}, "none.json: cannot read"},
      {{"--db", db_, "--reference", ref, "--format", "tex"}, "--format"},
      {{"--db", (dir_ / "missing.sqlite").string(), "--reference", ref}, "no such database"},
      {{"--db", db_}, "--reference"},
      {{"--db", db_, "--reference", ref, "--critical-from", "nope"}, "no campaign named 'nope'"},
  };
  for (const auto& [args, fragment] : cases) {
    std::string command = testing::flowarrest_command({"report", "compare"});
    for (const auto& a : args) command += " " + testing::shell_quote(a);
    const auto r = testing::run_shell(command, dir_);
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "missing.sqlite"));
  // report all refuses a bad reference before it writes anything.
  const auto all = testing::run_shell(
      testing::flowarrest_command({"report", "all", "--db", db_, "--reference", (dir_ / "bad.json").string(), "--out",
                                   (dir_ / "bundle").string()}), dir_);
  EXPECT_EQ(all.status, 2);
  EXPECT_FALSE(fs::exists(dir_ / "bundle"));
}

}  // namespace
}  // namespace flowarrest
