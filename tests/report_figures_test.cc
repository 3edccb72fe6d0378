// The figures (reports/figures.h), the report bundle (reports/bundle.h) and `flowarrest report
// figures|all`: each figure is a valid, non-empty PNG and SVG drawn from a hand-made database,
// degenerate campaigns give a clear error or a skipped figure, the bundle's tables are the
// database's numbers, and the commands write the files or fail with one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "analysis/bracket.h"
#include "db/store.h"
#include "reports/bundle.h"
#include "reports/critical_table.h"
#include "reports/estimates_table.h"
#include "reports/figures.h"
#include "reports/html_page.h"
#include "reports/gnuplot.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using db::Store;
using testing::flowarrest_command;
using testing::read_text;
using testing::run_shell;

std::vector<std::string> figure_names() {
  std::vector<std::string> names;
  for (const auto& f : reports::kFigures) names.push_back(f.name);
  return names;
}

std::string fmt_hash(double mu_s, double ratio, std::int64_t seed) {
  return "run-" + std::to_string(mu_s) + "-" + std::to_string(ratio) + "-" + std::to_string(seed);
}

// A done run with made-up observables: arrested runs settle (gdot decays to ~1e-7), flowing
// ones keep shearing.
void add_done_run(Store& store, std::int64_t campaign, double mu_s, double ratio, std::int64_t seed, bool arrests) {
  const db::RunCoordinates at{mu_s, ratio, 1e-4, 1000, seed};
  const std::string hash = fmt_hash(mu_s, ratio, seed);
  const auto [id, added] = store.add_run(campaign, hash, "{}", at);
  ASSERT_TRUE(added);
  store.mark_running(id, "host", 1);
  db::ResultRecord result;
  result.outcome = arrests ? "arrest" : "flow";
  if (arrests) result.t_arrest_tc = 100.0 / (0.5 - ratio);
  result.measured.assign(db::kMeasuredNames.size(), db::Measured{1.0, 0.01});
  auto set = [&](const std::string& name, double v) {
    for (std::size_t k = 0; k < db::kMeasuredNames.size(); ++k) {
      if (db::kMeasuredNames[k] == name) result.measured[k] = {v, 0.001};
    }
  };
  set("phi", 0.60 - 0.05 * ratio - 0.02 * mu_s);
  set("mu", ratio * (arrests ? 0.9 : 1.0));
  set("gdot", arrests ? 1e-7 : 0.01);
  set("I", arrests ? 1e-6 : 0.1 * (ratio - 0.35) * (ratio - 0.35));
  set("Z", arrests ? 4.2 - mu_s : 3.5 - 2 * ratio);
  set("ac", arrests ? 0.4 * ratio : 0.6 * ratio * ratio);
  result.strain = 1;
  result.steps = 1000;
  std::vector<db::TimeseriesPoint> series;
  for (int k = 0; k < 60; ++k) {
    const double t = 10.0 * k;
    const double gdot = arrests ? 0.01 * std::exp(-t / 50.0) + 1e-7 : 0.01 + 0.001 * std::sin(t);
    series.push_back({t, 0.58 + 0.01 * (1 - std::exp(-t / 100.0)), ratio, 1e-4, gdot, gdot * 3, 4.2, 0, 0, 0, 0});
  }
  store.mark_done(id, result, series);
}

class ReportFigures : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!reports::find_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: gnuplot-nox)";
    dir_ = testing::scratch_dir("report_figures");
    db_ = (dir_ / "results.sqlite").string();
    Store store = Store::open(db_);
    const auto sweep = store.create_or_get_campaign("sweep", "{}");
    for (double mu_s : {0.1, 0.5}) {
      for (double ratio : {0.0, 0.1, 0.2, 0.3}) add_done_run(store, sweep, mu_s, ratio, 1, true);
      add_done_run(store, sweep, mu_s, 0.4, 1, false);
      add_done_run(store, sweep, mu_s, 0.4, 2, true);  // mixed
      for (double ratio : {0.5, 0.6, 0.7}) add_done_run(store, sweep, mu_s, ratio, 1, false);
    }
    store.replace_critical_values(sweep, analysis::estimate_critical_values(store.state_points(sweep)));
    const auto single = store.create_or_get_campaign("single", "{}");
    for (double ratio : {0.2, 0.3}) add_done_run(store, single, 0.3, ratio, 3, true);
    for (double ratio : {0.5, 0.6}) add_done_run(store, single, 0.3, ratio, 3, false);
    store.replace_critical_values(single, analysis::estimate_critical_values(store.state_points(single)));
    const auto flowing = store.create_or_get_campaign("flowing", "{}");
    add_done_run(store, flowing, 0.3, 0.6, 1, false);
    add_done_run(store, flowing, 0.3, 0.7, 1, false);
    const auto queued = store.create_or_get_campaign("queued", "{}");
    store.add_run(queued, "queued-run", "{}", db::RunCoordinates{0.3, 0.5, 1e-4, 1000, 1});
    store.create_or_get_campaign("empty", "{}");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  static void expect_valid_figure(const fs::path& dir, const std::string& name) {
    const std::string png = read_text(dir / (name + ".png"));
    EXPECT_GT(png.size(), 1024u) << name;
    EXPECT_TRUE(png.starts_with(std::string("\x89PNG\r\n\x1a\n", 8))) << name;
    const std::string svg = read_text(dir / (name + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos) << name;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << name;
  }

  std::int64_t id_of(const Store& store, const std::string& name) const { return *store.find_campaign(name); }

  struct BadInput {
    std::vector<std::string> args;
    std::string fragment;  // of the one-line error
  };
  // `flowarrest report SUBCOMMAND args...` fails with one line naming the fragment, status 2
  // and nothing on standard output.
  void expect_bad_inputs(const std::string& subcommand, const std::vector<BadInput>& cases) const {
    for (const auto& c : cases) {
      std::string command = flowarrest_command({"report", subcommand});
      for (const auto& a : c.args) command += ' ' + testing::shell_quote(a);
      const auto r = run_shell(command, dir_);
      EXPECT_EQ(r.status, 2) << command;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
      EXPECT_EQ(r.out, "") << command;
    }
  }

  fs::path dir_;
  std::string db_;
};

TEST_F(ReportFigures, WritesEveryFigureAsPngAndSvg) {
  const Store store = Store::open(db_, Store::Mode::kReadOnly);
  const fs::path out = dir_ / "figures";
  const auto summary = reports::write_figures(store, id_of(store, "sweep"), out);
  for (const auto& k : summary.skipped) ADD_FAILURE() << k.name << ": " << k.reason;
  for (const auto& n : summary.notes) ADD_FAILURE() << n;
  ASSERT_EQ(summary.written.size(), 2 * reports::kFigures.size());
  for (const auto& name : figure_names()) {
    expect_valid_figure(out, name);
    EXPECT_EQ(std::count(summary.written.begin(), summary.written.end(), out / (name + ".png")), 1);
  }
  const std::vector<std::pair<std::string, std::vector<std::string>>> texts = {
      {"phase_diagram", {"mu = tau/p", "phi", "mu_s = 0.1", "mu_s = 0.5", "arrest", "flow", "mixed"}},
      {"phase_collapse", {"(mu - mu_c) / mu_c", "(phi - phi_c) / phi_c", "mu_s = 0.5"}},
      {"flow_rheology", {"mu - mu_c", "phi_c - phi", "mu_s = 0.1: alpha = ", "mu_s = 0.5: beta = "}},
      {"contact_structure", {"a^c / Z", "(Z - Z_c) / Z_c", "mu_s = 0.1: xi = ", "slope 1"}},
      {"critical_values", {"mu_c (bracket)", "mu_c (arrest-time fit)", "phi_J", "Z_J", "a^c_c", "mu_s"}},
      {"arrest_time", {"tau_a/p_a", "fit: mu_c = ", "mean arrest time (t_c)"}},
  };
  for (const auto& [name, fragments] : texts) {
    const std::string svg = read_text(out / (name + ".svg"));
    for (const auto& text : fragments) EXPECT_NE(svg.find(text), std::string::npos) << name << ": " << text;
  }
  const std::string series = read_text(out / "timeseries.svg");
  EXPECT_NE(series.find("arrested, tau_a/p_a = 0.4"), std::string::npos);  // the mixed point's arrested seed
  EXPECT_NE(series.find("flowing, tau_a/p_a = 0.4"), std::string::npos);
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

std::string fmt_figure_link(const std::string& name) { return "![" + name + "](figures/" + name + ".png)"; }

std::map<std::string, std::string> skipped_of(const reports::FiguresSummary& summary) {
  std::map<std::string, std::string> m;
  for (const auto& k : summary.skipped) m[k.name] = k.reason;
  return m;
}

bool has_note(const reports::FiguresSummary& summary, const std::string& fragment) {
  return std::any_of(summary.notes.begin(), summary.notes.end(),
                     [&](const std::string& n) { return n.find(fragment) != std::string::npos; });
}

TEST_F(ReportFigures, MissingKindSkipsOrNotesTheFigure) {
  const Store store = Store::open(db_, Store::Mode::kReadOnly);
  const fs::path out = dir_ / "flowing";
  const auto summary = reports::write_figures(store, id_of(store, "flowing"), out);
  const std::map<std::string, std::string> expected = {
      {"arrest_time", "no arrested runs"},
      {"phase_collapse", "no boundary has bracketed mu_c and phi_c"},
      {"flow_rheology", "no flowing state point above a bracketed mu_c or below a bracketed phi_c"},
      {"critical_values", "no critical values yet"},
  };
  EXPECT_EQ(skipped_of(summary), expected);
  for (const auto& [name, reason] : expected) EXPECT_FALSE(fs::exists(out / (name + ".png"))) << name;
  for (const char* name : {"phase_diagram", "timeseries", "contact_structure"}) expect_valid_figure(out, name);
  EXPECT_NE(read_text(out / "timeseries.svg").find("no arrested run at mu_s = 0.3"), std::string::npos);
  EXPECT_NE(read_text(out / "phase_diagram.svg").find("(no arrested state points)"), std::string::npos);
  EXPECT_TRUE(has_note(summary, "phase_diagram: no arrested state points"));
  EXPECT_TRUE(has_note(summary, "contact_structure: no boundary with bracketed mu_c and Z_c"));
}

TEST_F(ReportFigures, SingleFrictionSkipsOnlyTheFrictionFigure) {
  const Store store = Store::open(db_, Store::Mode::kReadOnly);
  const fs::path out = dir_ / "single";
  const auto summary = reports::write_figures(store, id_of(store, "single"), out);
  const std::map<std::string, std::string> expected = {
      {"critical_values", "one mu_s only (0.3): critical values against mu_s need two or more"}};
  EXPECT_EQ(skipped_of(summary), expected);
  EXPECT_TRUE(has_note(summary, "arrest_time: no divergence fit at mu_s = 0.3"));  // two arrested points
  for (const char* name : {"phase_diagram", "phase_collapse", "flow_rheology", "contact_structure"}) {
    expect_valid_figure(out, name);
  }
}

TEST_F(ReportFigures, NothingToPlotIsAClearError) {
  const Store store = Store::open(db_, Store::Mode::kReadOnly);
  for (const auto& [name, message] :
       std::vector<std::pair<std::string, std::string>>{{"queued", "campaign 'queued' has no done runs: nothing to plot"},
                                                        {"empty", "campaign 'empty' has no state points: nothing to plot"}}) {
    try {
      reports::write_figures(store, id_of(store, name), dir_ / name);
      ADD_FAILURE() << name << ": no error";
    } catch (const reports::ReportDataError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
    EXPECT_FALSE(fs::exists(dir_ / name / "phase_diagram.png")) << name;
  }
}

TEST_F(ReportFigures, QuotesTextForGnuplot) {
  EXPECT_EQ(reports::gnuplot_quote("it's\nhere"), "'it''s here'");
}

TEST_F(ReportFigures, CliWritesTheFilesAndPrintsThem) {
  const fs::path out = dir_ / "cli";
  const auto r = run_shell(
      flowarrest_command({"report", "figures", "--db", db_, "--campaign", "sweep", "--out", out.string()}), dir_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const auto& name : figure_names()) {
    expect_valid_figure(out, name);
    EXPECT_NE(r.out.find((out / (name + ".svg")).string()), std::string::npos) << r.out;
  }
}

TEST_F(ReportFigures, CliBadInputsGiveOneLineAndStatusTwo) {
  const std::string out = (dir_ / "bad").string();
  const std::vector<BadInput> cases = {
      {{"--db", db_, "--campaign", "nope", "--out", out}, "no campaign named 'nope'"},
      {{"--db", (dir_ / "missing.sqlite").string(), "--out", out}, "no such database"},
      {{"--db", db_, "--campaign", "queued", "--out", out}, "has no done runs: nothing to plot"},
      {{"--db", db_, "--campaign", "sweep"}, "--out"},
  };
  expect_bad_inputs("figures", cases);
}

TEST_F(ReportFigures, BundleHoldsTablesFiguresAndAReadmeShowingThem) {
  const Store store = Store::open(db_, Store::Mode::kReadOnly);
  const fs::path out = dir_ / "reports" / "sweep";
  const auto summary = reports::write_bundle(store, id_of(store, "sweep"), "results.sqlite", out);
  EXPECT_EQ(summary.files.size(), 9 + 2 * reports::kFigures.size());  // index.html with the README
  for (const auto& f : summary.files) EXPECT_GT(fs::file_size(out / f), 0u) << f;
  EXPECT_EQ(read_text(out / "index.html"),
            reports::render_html_page("Campaign sweep", read_text(out / "README.md"), out))
      << "the README's page, its figures inline";
  for (const auto& name : figure_names()) expect_valid_figure(out / "figures", name);

  // The tables are the database's records, at full precision.
  const reports::CriticalTable table = reports::build_critical_table(store.critical_values(id_of(store, "sweep")));
  EXPECT_EQ(read_text(out / "critical.csv"), reports::render_csv(table));
  EXPECT_EQ(read_text(out / "critical.tex"), reports::render_latex(table));
  const reports::EstimatesTable estimates =
      reports::build_estimates_table(store.critical_values(id_of(store, "sweep")));
  EXPECT_EQ(read_text(out / "estimates.csv"), reports::render_estimates_csv(estimates));
  const std::string readme = read_text(out / "README.md");
  EXPECT_NE(readme.find(reports::render_markdown(table)), std::string::npos);
  EXPECT_NE(readme.find(reports::render_estimates_markdown(estimates)), std::string::npos);
  const auto& mu_c = reports::cell(*reports::find_row(table, 0.1, 1e-4, 1000), "mu_c");
  ASSERT_TRUE(mu_c.value);
  EXPECT_NE(readme.find(reports::display(mu_c)), std::string::npos);
  EXPECT_NE(read_text(out / "flow_scaling.md").find("alpha: mu - mu_c ~ I^alpha"), std::string::npos);
  for (const auto& f : reports::kFigures) {
    EXPECT_NE(readme.find(fmt_figure_link(f.name)), std::string::npos) << f.name;
    EXPECT_NE(readme.find(f.caption), std::string::npos) << f.name;
  }
  EXPECT_NE(readme.find("# Campaign sweep"), std::string::npos);
  EXPECT_NE(readme.find("No parameters were recorded."), std::string::npos);  // the fixture's config is {}
  EXPECT_NE(readme.find("18 runs: 18 done"), std::string::npos) << readme;
}

TEST_F(ReportFigures, BundleIsReplacedWholeAndSaysWhatWasNotDrawn) {
  const Store store = Store::open(db_, Store::Mode::kReadOnly);
  const fs::path out = dir_ / "single";
  reports::write_bundle(store, id_of(store, "sweep"), "results.sqlite", out);
  ASSERT_TRUE(fs::exists(out / "figures" / "critical_values.png"));
  reports::write_bundle(store, id_of(store, "single"), "results.sqlite", out);
  EXPECT_FALSE(fs::exists(out / "figures" / "critical_values.png"));  // the old bundle is gone, not mixed in
  const std::string readme = read_text(out / "README.md");
  EXPECT_NE(readme.find("# Campaign single"), std::string::npos);
  EXPECT_NE(readme.find("Not drawn: one mu_s only (0.3): critical values against mu_s need two or more."),
            std::string::npos) << readme;
  EXPECT_EQ(readme.find(fmt_figure_link("critical_values")), std::string::npos);
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << entry.path();
    EXPECT_EQ(entry.path().filename().string().find(".old"), std::string::npos) << entry.path();
  }
}

TEST_F(ReportFigures, CliReportAllWritesTheBundle) {
  const fs::path out = dir_ / "reports" / "sweep";
  const auto r = run_shell(
      flowarrest_command({"report", "all", "--db", db_, "--campaign", "sweep", "--out", out.string()}), dir_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find((out / "README.md").string()), std::string::npos) << r.out;
  EXPECT_NE(read_text(out / "README.md").find("From `" + db_ + "`"), std::string::npos);
  expect_valid_figure(out / "figures", "phase_diagram");
  EXPECT_FALSE(fs::exists(out / "comparison.md")) << "no reference, no comparison";
}

TEST_F(ReportFigures, CliReportAllWithAReferenceAddsTheComparison) {
  testing::write_text(dir_ / "ref.json", R"({"source": "a paper", "values": [
      {"quantity": "mu_c", "mu_s": 0.1, "stated": "0.3 ± 0.01"}, {"quantity": "xi", "mu_s": 0.7, "stated": "4.0"}]})");
  const fs::path out = dir_ / "reports" / "compared";
  const auto r = run_shell(flowarrest_command({"report", "all", "--db", db_, "--campaign", "sweep", "--reference",
                                               (dir_ / "ref.json").string(), "--out", out.string()}),
                           dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string comparison = read_text(out / "comparison.md");
  EXPECT_NE(comparison.find("Reference: a paper."), std::string::npos) << comparison;
  EXPECT_NE(comparison.find("| mu_c | 0.1 | 0.0001 | 1000 | 0.3 ± 0.01 |"), std::string::npos) << comparison;
  EXPECT_NE(comparison.find("| xi | 0.7 | - | - | 4.0 (± 0.05, its rounding) |  | not measured: no boundary"),
            std::string::npos) << comparison;
  const std::string readme = read_text(out / "README.md");
  EXPECT_NE(readme.find("## Against the reference"), std::string::npos);
  EXPECT_NE(readme.find(comparison), std::string::npos) << "the README shows the comparison as written";
  EXPECT_NE(read_text(out / "comparison.csv").find("quantity,mu_s,p_a,N,reference,"), std::string::npos);
}

TEST_F(ReportFigures, CliReportAllFitsAgainstTheCriticalValuesOfTheCampaignNamed) {
  {
    Store store = Store::open(db_);
    const auto longer = store.create_or_get_campaign("longer", "{}");
    for (double ratio : {0.2, 0.45}) add_done_run(store, longer, 0.3, ratio, 4, true);
    add_done_run(store, longer, 0.3, 0.5, 4, false);
    store.replace_critical_values(longer, analysis::estimate_critical_values(store.state_points(longer)));
  }
  const fs::path out = dir_ / "reports" / "single";
  auto flow_scaling_row = [&](const std::string& extra) {
    const auto r = run_shell(
        flowarrest_command({"report", "all", "--db", db_, "--campaign", "single", "--out", out.string()}) + extra, dir_);
    EXPECT_EQ(r.status, 0) << r.err;
    const std::string csv = read_text(out / "flow_scaling.csv");
    return csv.substr(csv.find('\n') + 1);
  };
  const std::string own = flow_scaling_row("");
  const std::string borrowed = flow_scaling_row(" --critical-from longer");
  EXPECT_TRUE(own.ends_with(",\n")) << own;
  EXPECT_TRUE(borrowed.ends_with(",longer\n")) << borrowed;
  EXPECT_NE(own, borrowed) << "mu_c 0.475 of the longer campaign, not its own 0.4, enters alpha";
  EXPECT_NE(read_text(out / "flow_scaling.md").find("| campaign longer |"), std::string::npos);
}

TEST_F(ReportFigures, CliReportAllBadInputsGiveOneLineAndStatusTwo) {
  const fs::path blocker = dir_ / "a_file";
  testing::write_text(blocker, "not a directory\n");
  const fs::path users = dir_ / "users_directory";  // not a report: must survive a mistyped --out
  fs::create_directories(users);
  testing::write_text(users / "notes.txt", "keep me\n");
  const std::vector<BadInput> cases = {
      {{"--db", db_, "--campaign", "nope", "--out", (dir_ / "r").string()}, "no campaign named 'nope'"},
      {{"--db", db_, "--campaign", "empty", "--out", (dir_ / "r").string()}, "has no state points: nothing to plot"},
      {{"--db", db_, "--campaign", "sweep", "--out", (blocker / "r").string()}, "cannot write the report"},
      {{"--db", db_, "--campaign", "sweep", "--out", blocker.string()}, "exists and is not a directory"},
      {{"--db", db_, "--campaign", "sweep", "--out", users.string()}, "exists and is not a flowarrest report"},
      {{"--db", db_, "--campaign", "sweep"}, "--out"},
      {{"--db", db_, "--campaign", "sweep", "--critical-from", "nope", "--out", (dir_ / "r").string()},
       "no campaign named 'nope'"},
      {{"--db", db_, "--campaign", "sweep", "--critical-from", "queued", "--out", (dir_ / "r").string()},
       "campaign 'queued': no critical values yet"},
  };
  expect_bad_inputs("all", cases);
  EXPECT_FALSE(fs::exists(dir_ / "r"));
  EXPECT_EQ(read_text(blocker), "not a directory\n");
  EXPECT_EQ(read_text(users / "notes.txt"), "keep me\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(users), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace flowarrest
