// The critical-value table (reports/) and `flowarrest report critical`: the table's numbers
// against the records stored in the database, in every format, and the command's errors.
#include <gtest/gtest.h>

#include <cmath>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "db/store.h"
#include "reports/critical_table.h"
#include "reports/gnuplot.h"
#include "reports/estimates_table.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using db::CriticalValueRecord;
using db::Store;
using testing::flowarrest_command;
using testing::read_text;
using testing::run_shell;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) fields.push_back(field);
  if (!line.empty() && line.back() == sep) fields.push_back("");
  return fields;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' '), e = s.find_last_not_of(' ');
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// Two boundaries: mu_s = 0.1 bracketed on both sides, mu_s = 0.5 with arrested points only.
std::vector<CriticalValueRecord> hand_made_records() {
  auto at = [](double mu_s, const char* name, std::optional<double> value, double error, const char* bound = "") {
    return CriticalValueRecord{mu_s, 1e-4, 1000, name, value, error, bound, ""};
  };
  return {
      at(0.1, "state_points", 5, 0),
      at(0.1, "runs", 10, 0),
      at(0.1, "mu_c", 0.342, 0.012),
      at(0.1, "phi_c", 0.5873, 0.0011),
      at(0.1, "Z_c", 4.21, 0.13),
      at(0.1, "ac_c", 0.061, 0.0042),
      at(0.1, "phi_J", 0.6391, 0.0007),
      at(0.1, "Z_J", 4.62, 0.05),
      at(0.1, "bracket_low", 0.3, 0),
      at(0.1, "bracket_high", 0.35, 0),
      at(0.1, "bracket_width", 0.021, 0.004),
      at(0.1, "mu_c_fit", 0.338, 0.017),
      at(0.5, "state_points", 3, 0),
      at(0.5, "runs", 6, 0),
      at(0.5, "mu_c", std::nullopt, 0, "> 0.45"),
      at(0.5, "phi_c", std::nullopt, 0, "unbracketed (no flowing state point)"),
      at(0.5, "Z_c", std::nullopt, 0, "unbracketed (no flowing state point)"),
      at(0.5, "ac_c", std::nullopt, 0, "unbracketed (no flowing state point)"),
      at(0.5, "phi_J", 0.6312, 0.0009),
      at(0.5, "Z_J", 4.41, 0.06),
      at(0.5, "bracket_low", 0.4, 0),
      at(0.5, "bracket_high", std::nullopt, 0, "no flowing state point"),
      at(0.5, "bracket_width", std::nullopt, 0, "unbracketed (no flowing state point)"),
      at(0.5, "mu_c_fit", std::nullopt, 0, "not fitted"),
  };
}

// The records as stored and read back, so every check is against the database.
class Report : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir("report");
    db_ = (dir_ / "results.sqlite").string();
    Store store = Store::open(db_);
    const auto id = store.create_or_get_campaign("sweep", "{}");
    store.replace_critical_values(id, hand_made_records());
    store.create_or_get_campaign("empty", "{}");
    records_ = store.critical_values(id);
  }
  void TearDown() override { fs::remove_all(dir_); }

  reports::CriticalTable table() const { return reports::build_critical_table(records_); }

  fs::path dir_;
  std::string db_;
  std::vector<CriticalValueRecord> records_;
};

TEST_F(Report, BuildsOneRowPerBoundaryWithTheStoredValues) {
  ASSERT_EQ(records_.size(), hand_made_records().size());
  const auto t = table();
  ASSERT_EQ(t.rows.size(), 2u);
  const auto& row = t.rows[0];
  EXPECT_EQ(row.mu_s, 0.1);
  EXPECT_EQ(row.pressure, 1e-4);
  EXPECT_EQ(row.n, 1000);
  EXPECT_EQ(row.state_points, 5);
  EXPECT_EQ(row.runs, 10);
  EXPECT_EQ(row.bracket_low, 0.3);
  EXPECT_EQ(row.bracket_high, 0.35);
  ASSERT_EQ(row.cells.size(), reports::kCriticalQuantities.size());
  for (std::size_t k = 0; k < reports::kCriticalQuantities.size(); ++k) {
    const std::string name = reports::kCriticalQuantities[k].record;
    for (const auto& r : records_) {
      if (r.mu_s == 0.1 && r.name == name) {
        EXPECT_EQ(row.cells[k].value, r.value) << name;
        EXPECT_EQ(row.cells[k].error, r.error) << name;
      }
    }
  }
  EXPECT_FALSE(t.rows[1].cells[0].value);
  EXPECT_EQ(t.rows[1].cells[0].bound, "> 0.45");
  EXPECT_FALSE(t.rows[1].bracket_high);
}

TEST_F(Report, MarkdownShowsValuesWithErrorsAndBoundsNeverNumbers) {
  const auto lines = lines_of(reports::render_markdown(table()));
  ASSERT_EQ(lines.size(), 4u);  // heading, rule, two rows
  const auto heading = split(lines[0], '|');
  std::map<std::string, std::size_t> column;
  for (std::size_t k = 0; k < heading.size(); ++k) column[trim(heading[k])] = k;
  const auto bracketed = split(lines[2], '|'), unbracketed = split(lines[3], '|');
  auto cell = [&](const std::vector<std::string>& row, const std::string& name) { return trim(row.at(column.at(name))); };
  EXPECT_EQ(cell(bracketed, "mu_s"), "0.1");
  EXPECT_EQ(cell(bracketed, "mu_c"), "0.342 ± 0.012");
  EXPECT_EQ(cell(bracketed, "phi_c"), "0.5873 ± 0.0011");
  EXPECT_EQ(cell(bracketed, "Z_c"), "4.21 ± 0.13");
  EXPECT_EQ(cell(bracketed, "ac_c"), "0.0610 ± 0.0042");
  EXPECT_EQ(cell(bracketed, "phi_J"), "0.63910 ± 0.00070");
  EXPECT_EQ(cell(bracketed, "Z_J"), "4.620 ± 0.050");
  EXPECT_EQ(cell(bracketed, "points"), "5");
  EXPECT_EQ(cell(bracketed, "runs"), "10");
  EXPECT_EQ(cell(bracketed, "bracket width"), "0.0210 ± 0.0040");
  EXPECT_EQ(cell(bracketed, "bracket tau_a/p_a"), "0.3 .. 0.35");

  EXPECT_EQ(cell(unbracketed, "mu_s"), "0.5");
  EXPECT_EQ(cell(unbracketed, "mu_c"), "> 0.45");
  for (const char* name : {"phi_c", "Z_c", "ac_c", "bracket width"}) {
    EXPECT_EQ(cell(unbracketed, name), "unbracketed") << name;
  }
  EXPECT_EQ(cell(unbracketed, "mu_c (fit)"), "not fitted");
  EXPECT_EQ(cell(unbracketed, "phi_J"), "0.63120 ± 0.00090");
  EXPECT_EQ(cell(unbracketed, "bracket tau_a/p_a"), "0.4 .. ?");
}

TEST_F(Report, CsvParsesBackToTheStoredDoubles) {
  const auto lines = lines_of(reports::render_csv(table()));
  ASSERT_EQ(lines.size(), 3u);
  const auto heading = split(lines[0], ',');
  std::map<std::string, std::size_t> column;
  for (std::size_t k = 0; k < heading.size(); ++k) column[heading[k]] = k;
  const auto bracketed = split(lines[1], ','), unbracketed = split(lines[2], ',');
  ASSERT_EQ(bracketed.size(), heading.size());
  ASSERT_EQ(unbracketed.size(), heading.size());
  for (const auto& r : records_) {
    const auto& row = r.mu_s == 0.1 ? bracketed : unbracketed;
    if (!column.count(r.name + "_bound")) continue;  // counts and bracket sides: below
    if (r.value) {
      EXPECT_EQ(std::stod(row[column.at(r.name)]), *r.value) << r.name;
      EXPECT_EQ(std::stod(row[column.at(r.name + "_err")]), r.error) << r.name;
      EXPECT_EQ(row[column.at(r.name + "_bound")], "") << r.name;
    } else {
      EXPECT_EQ(row[column.at(r.name)], "") << r.name;
      EXPECT_EQ(row[column.at(r.name + "_err")], "") << r.name;
      EXPECT_EQ(row[column.at(r.name + "_bound")], r.bound) << r.name;
    }
  }
  EXPECT_EQ(std::stod(bracketed[column.at("mu_s")]), 0.1);
  EXPECT_EQ(std::stod(bracketed[column.at("p_a")]), 1e-4);
  EXPECT_EQ(bracketed[column.at("N")], "1000");
  EXPECT_EQ(bracketed[column.at("state_points")], "5");
  EXPECT_EQ(bracketed[column.at("runs")], "10");
  EXPECT_EQ(std::stod(bracketed[column.at("bracket_low")]), 0.3);
  EXPECT_EQ(std::stod(bracketed[column.at("bracket_high")]), 0.35);
  EXPECT_EQ(unbracketed[column.at("mu_c_bound")], "> 0.45");
  EXPECT_EQ(unbracketed[column.at("bracket_high")], "");
}

TEST_F(Report, LatexIsATabularWithPlusMinusAndEscapedBounds) {
  const std::string tex = reports::render_latex(table());
  EXPECT_TRUE(tex.starts_with("\\begin{tabular}{"));
  EXPECT_NE(tex.find("\\end{tabular}"), std::string::npos);
  EXPECT_NE(tex.find("0.342 $\\pm$ 0.012"), std::string::npos);
  EXPECT_NE(tex.find("$a_c^c$"), std::string::npos);
  EXPECT_NE(tex.find("$>$ 0.45"), std::string::npos);
  EXPECT_EQ(tex.find("±"), std::string::npos);
  const auto lines = lines_of(tex);
  std::size_t rows = 0;
  for (const auto& line : lines) {
    if (!line.ends_with("\\\\")) continue;
    ++rows;
    std::size_t amps = 0;
    for (char c : line) amps += c == '&';
    EXPECT_EQ(amps, 3 + reports::kCriticalQuantities.size() + 3 - 1) << line;
  }
  EXPECT_EQ(rows, 3u);  // heading and two boundaries
}

TEST_F(Report, ParsesFormatNames) {
  EXPECT_EQ(reports::parse_report_format("md"), reports::ReportFormat::kMarkdown);
  EXPECT_EQ(reports::parse_report_format("csv"), reports::ReportFormat::kCsv);
  EXPECT_EQ(reports::parse_report_format("tex"), reports::ReportFormat::kLatex);
  EXPECT_THROW(reports::parse_report_format("pdf"), std::invalid_argument);
}

TEST_F(Report, CliPrintsMarkdownToStandardOutput) {
  const auto r = run_shell(flowarrest_command({"report", "critical", "--db", db_, "--campaign", "sweep"}), dir_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, reports::render_markdown(table()) + "\n" +
                       reports::render_estimates_markdown(reports::build_estimates_table(records_)));
  EXPECT_NE(r.out.find("0.342 ± 0.012"), std::string::npos);
  EXPECT_EQ(r.err, "");
}

// --estimate picks the method whose values the table shows, the bracket's filling in the rest.
TEST_F(Report, CliShowsTheChosenEstimatorsValues) {
  {
    Store store = Store::open(db_);
    auto records = hand_made_records();
    CriticalValueRecord model{0.1, 1e-4, 1000, "mu_c", 0.3471, 0.0043, "", "probit over 10 runs"};
    model.method = "outcome_model";
    model.low95 = 0.339;
    model.high95 = 0.356;
    records.push_back(model);
    store.replace_critical_values(*store.find_campaign("sweep"), records);
  }
  const auto r = run_shell(
      flowarrest_command({"report", "critical", "--db", db_, "--campaign", "sweep", "--estimate", "outcome_model",
                          "--format", "csv"}),
      dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[1].rfind("0.10000000000000001,0.0001,1000,0.34710000000000002,0.0043,,0.58730000000000004,", 0), 0u)
      << lines[1] << ": the model's mu_c, the bracket's phi_c";
  const auto md = run_shell(flowarrest_command({"report", "critical", "--db", db_, "--campaign", "sweep"}), dir_);
  ASSERT_EQ(md.status, 0) << md.err;
  EXPECT_NE(md.out.find("0.342 ± 0.012"), std::string::npos) << "the bracket's by default";
  EXPECT_NE(md.out.find("| 0.1 | 0.0001 | 1000 | mu_c | 0.342 ± 0.012 | 0.3471 ± 0.0043 |"), std::string::npos)
      << md.out;
}

TEST_F(Report, CliWritesOutFileAndPrintsNothing) {
  const fs::path out = dir_ / "critical.csv";
  const auto r = run_shell(
      flowarrest_command({"report", "critical", "--db", db_, "--campaign", "sweep", "--format", "csv", "--out",
                          out.string()}),
      dir_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(read_text(out), reports::render_csv(table()));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(Report, SeveralCampaignsShareOneTableWithACampaignColumn) {
  {
    Store store = Store::open(db_);
    const auto other = store.create_or_get_campaign("light cell", "{}");
    store.replace_critical_values(other, {CriticalValueRecord{0.1, 1e-4, 1000, "mu_c", 0.371, 0.02, "", ""}});
  }
  const auto r = run_shell(
      flowarrest_command({"report", "critical", "--db", db_, "--campaign", "sweep", "--campaign", "light cell"}), dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_GE(lines.size(), 2u + 2u + 1u) << r.out;  // heading, rule, two rows of sweep, one of the other
  EXPECT_EQ(lines[5], "") << r.out;                // then each campaign's three estimators
  EXPECT_EQ(lines[0].rfind("| campaign | mu_s | p_a | N | mu_c |", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("|---|---:|---:|---:|---|", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("| sweep | 0.1 | 0.0001 | 1000 | 0.342 ± 0.012 |", 0), 0u) << lines[2];
  EXPECT_EQ(lines[4].rfind("| light cell | 0.1 | 0.0001 | 1000 | 0.371 ± 0.020 |", 0), 0u) << lines[4];
  const auto sweep_estimates = r.out.find("Campaign sweep, the three estimators:");
  const auto light_estimates = r.out.find("Campaign light cell, the three estimators:");
  ASSERT_NE(sweep_estimates, std::string::npos) << r.out;
  ASSERT_NE(light_estimates, std::string::npos) << r.out;
  EXPECT_LT(sweep_estimates, r.out.find("| 0.1 | 0.0001 | 1000 | mu_c | 0.342 ± 0.012 | 0.3471 ± 0.0043 |")) << r.out;
  EXPECT_NE(r.out.find("| 0.1 | 0.0001 | 1000 | mu_c | 0.371 ± 0.020 |", light_estimates), std::string::npos) << r.out;
  const auto csv = run_shell(flowarrest_command({"report", "critical", "--db", db_, "--campaign", "sweep", "--campaign",
                                                 "light cell", "--format", "csv"}),
                             dir_);
  ASSERT_EQ(csv.status, 0) << csv.err;
  const auto csv_lines = lines_of(csv.out);
  ASSERT_EQ(csv_lines.size(), 4u);
  EXPECT_EQ(csv_lines[0].rfind("campaign,mu_s,p_a,N,mu_c,mu_c_err,", 0), 0u);
  EXPECT_EQ(csv_lines[3].rfind("light cell,0.10000000000000001,0.0001,1000,0.371,", 0), 0u) << csv_lines[3];
  // Every campaign must have values, and LaTeX is one campaign's table only.
  for (const auto& [args, fragment] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--campaign", "sweep", "--campaign", "empty"}, "campaign 'empty': no critical values yet"},
           {{"--campaign", "sweep", "--campaign", "light cell", "--format", "tex"}, "--format"},
           {{"--campaign", "sweep", "--campaign", "nope"}, "no campaign named 'nope'"}}) {
    std::string command = flowarrest_command({"report", "critical", "--db", db_});
    for (const auto& a : args) command += " " + testing::shell_quote(a);
    const auto bad = run_shell(command, dir_);
    EXPECT_EQ(bad.status, 2) << command;
    EXPECT_EQ(lines_of(bad.err).size(), 1u) << bad.err;
    EXPECT_NE(bad.err.find(fragment), std::string::npos) << bad.err;
  }
}

TEST_F(Report, CliBadInputsGiveOneLineAndStatusTwo) {
  struct Case {
    std::vector<std::string> args;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {{"--db", db_, "--campaign", "sweep", "--format", "pdf"}, "--format"},
      {{"--db", db_, "--campaign", "sweep", "--estimate", "probit"}, "--estimate"},
      {{"--db", db_, "--campaign", "nope"}, "no campaign named 'nope'"},
      {{"--db", db_}, "several campaigns"},
      {{"--db", (dir_ / "missing.sqlite").string()}, "no such database"},
      {{"--db", db_, "--campaign", "empty"}, "no critical values yet: run or resume the campaign"},
  };
  for (const auto& c : cases) {
    std::string command = flowarrest_command({"report", "critical"});
    for (const auto& a : c.args) {
      command += ' ';
      command += testing::shell_quote(a);
    }
    const auto r = run_shell(command, dir_);
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "") << command;
  }
  EXPECT_FALSE(fs::exists(dir_ / "missing.sqlite"));
}

// report finite-size: the boundaries of two campaigns at one mu_s, by N, and the limit; its
// bad inputs are one line and status 2.
TEST_F(Report, CliFiniteSizeTablesEverySizeAndTheLimit) {
  {
    Store store = Store::open(db_);
    auto at = [](std::int64_t n, double value) {
      CriticalValueRecord r{0.3, 1e-4, n, "mu_c", value, 0.004, "", ""};
      r.method = "outcome_model";
      return r;
    };
    auto mu = [](double n) { return 0.36 + 0.9 / std::sqrt(n); };
    store.replace_critical_values(store.create_or_get_campaign("sizes", "{}"), {at(500, mu(500)), at(2000, mu(2000))});
    store.replace_critical_values(store.create_or_get_campaign("paper", "{}"), {at(8000, mu(8000)), at(10000, mu(10000))});
  }
  const auto r = run_shell(flowarrest_command({"report", "finite-size", "--db", db_, "--campaign", "sizes", "--campaign",
                                               "paper", "--mu-s", "0.3", "--quantity", "mu_c", "--format", "csv"}),
                           dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 6u) << r.out;  // heading, four sizes, the limit
  EXPECT_EQ(lines[1].rfind("mu_c,sizes,500,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[4].rfind("mu_c,paper,10000,", 0), 0u) << lines[4];
  EXPECT_EQ(lines[5].rfind("mu_c,limit,inf,,0.35999", 0), 0u) << lines[5];
  if (reports::find_gnuplot()) {
    const fs::path figures = dir_ / "sizes";
    const auto drawn = run_shell(flowarrest_command({"report", "finite-size", "--db", db_, "--campaign", "sizes",
                                                     "--campaign", "paper", "--mu-s", "0.3", "--figures",
                                                     figures.string(), "--out", (dir_ / "sizes.md").string()}),
                                 dir_);
    ASSERT_EQ(drawn.status, 0) << drawn.err;
    EXPECT_GT(fs::file_size(figures / "finite_size_mu_c.svg"), 0u);
    EXPECT_TRUE(fs::exists(figures / "finite_size_mu_c.png"));
    EXPECT_NE(drawn.err.find("skipped finite_size_phi_c: no fit"), std::string::npos) << drawn.err;
  }
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--campaign", "sizes", "--mu-s", "0.7"}, "no outcome_model estimates at mu_s = 0.7"},
      {{"--campaign", "sizes", "--mu-s", "0.3", "--quantity", "mu"}, "--quantity"},
      {{"--campaign", "sizes", "--mu-s", "0.3", "--format", "tex"}, "--format"},
      {{"--campaign", "sizes", "--mu-s", "0.3", "--min-exponent", "2", "--max-exponent", "1"}, "--max-exponent"},
      {{"--campaign", "sizes"}, "--mu-s"},
      {{"--campaign", "nope", "--mu-s", "0.3"}, "no campaign named 'nope'"},
  };
  for (const auto& [args, fragment] : bad) {
    std::string command = flowarrest_command({"report", "finite-size", "--db", db_});
    for (const auto& a : args) command += " " + testing::shell_quote(a);
    const auto e = run_shell(command, dir_);
    EXPECT_EQ(e.status, 2) << command;
    EXPECT_EQ(lines_of(e.err).size(), 1u) << e.err;
    EXPECT_NE(e.err.find(fragment), std::string::npos) << e.err;
    EXPECT_EQ(e.out, "") << command;
  }
}

}  // namespace
}  // namespace flowarrest
