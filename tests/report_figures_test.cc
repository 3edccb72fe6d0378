// The figures (reports/figures.h) and `flowarrest report figures`: each figure is a valid,
// non-empty PNG and SVG drawn from a hand-made database, degenerate campaigns give a clear
// error or a skipped figure, and the command writes the files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "db/store.h"
#include "reports/figures.h"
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

const char* const kFigures[] = {"phase_diagram", "timeseries", "arrest_time"};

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
  set("I", arrests ? 1e-6 : 0.03);
  result.strain = 1;
  result.steps = 1000;
  std::vector<db::TimeseriesPoint> series;
  for (int k = 0; k < 60; ++k) {
    const double t = 10.0 * k;
    const double gdot = arrests ? 0.01 * std::exp(-t / 50.0) + 1e-7 : 0.01 + 0.001 * std::sin(t);
    series.push_back({t, 0.58 + 0.01 * (1 - std::exp(-t / 100.0)), ratio, 1e-4, gdot, gdot * 3, 4.2});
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
      add_done_run(store, sweep, mu_s, 0.2, 1, true);
      add_done_run(store, sweep, mu_s, 0.3, 1, true);
      add_done_run(store, sweep, mu_s, 0.4, 1, false);
      add_done_run(store, sweep, mu_s, 0.4, 2, true);  // mixed
      add_done_run(store, sweep, mu_s, 0.5, 1, false);
    }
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

  fs::path dir_;
  std::string db_;
};

TEST_F(ReportFigures, WritesEveryFigureAsPngAndSvg) {
  const Store store = Store::open(db_, Store::Mode::kReadOnly);
  const fs::path out = dir_ / "figures";
  const auto summary = reports::write_figures(store, id_of(store, "sweep"), out);
  EXPECT_TRUE(summary.skipped.empty());
  EXPECT_TRUE(summary.notes.empty());
  ASSERT_EQ(summary.written.size(), 6u);
  for (const char* name : kFigures) {
    expect_valid_figure(out, name);
    EXPECT_EQ(std::count(summary.written.begin(), summary.written.end(), out / (std::string(name) + ".png")), 1);
  }
  const std::string phase = read_text(out / "phase_diagram.svg");
  for (const char* text : {"mu = tau/p", "phi", "mu_s = 0.1", "mu_s = 0.5", "arrest", "flow", "mixed"}) {
    EXPECT_NE(phase.find(text), std::string::npos) << text;
  }
  const std::string series = read_text(out / "timeseries.svg");
  EXPECT_NE(series.find("arrested, tau_a/p_a = 0.4"), std::string::npos);  // the mixed point's arrested seed
  EXPECT_NE(series.find("flowing, tau_a/p_a = 0.4"), std::string::npos);
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(ReportFigures, MissingKindSkipsOrNotesTheFigure) {
  const Store store = Store::open(db_, Store::Mode::kReadOnly);
  const fs::path out = dir_ / "flowing";
  const auto summary = reports::write_figures(store, id_of(store, "flowing"), out);
  ASSERT_EQ(summary.skipped.size(), 1u);
  EXPECT_EQ(summary.skipped[0].name, "arrest_time");
  EXPECT_EQ(summary.skipped[0].reason, "no arrested runs");
  EXPECT_FALSE(fs::exists(out / "arrest_time.png"));
  expect_valid_figure(out, "phase_diagram");
  expect_valid_figure(out, "timeseries");
  EXPECT_NE(read_text(out / "timeseries.svg").find("no arrested run at mu_s = 0.3"), std::string::npos);
  EXPECT_EQ(summary.notes.size(), 2u);  // phase diagram and time series: no arrested state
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
  for (const char* name : kFigures) {
    expect_valid_figure(out, name);
    EXPECT_NE(r.out.find((out / (std::string(name) + ".svg")).string()), std::string::npos) << r.out;
  }
}

TEST_F(ReportFigures, CliBadInputsGiveOneLineAndStatusTwo) {
  struct Case {
    std::vector<std::string> args;
    std::string fragment;
  };
  const std::string out = (dir_ / "bad").string();
  const std::vector<Case> cases = {
      {{"--db", db_, "--campaign", "nope", "--out", out}, "no campaign named 'nope'"},
      {{"--db", (dir_ / "missing.sqlite").string(), "--out", out}, "no such database"},
      {{"--db", db_, "--campaign", "queued", "--out", out}, "has no done runs: nothing to plot"},
      {{"--db", db_, "--campaign", "sweep"}, "--out"},
  };
  for (const auto& c : cases) {
    std::string command = flowarrest_command({"report", "figures"});
    for (const auto& a : c.args) command += ' ' + testing::shell_quote(a);
    const auto r = run_shell(command, dir_);
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "") << command;
  }
}

}  // namespace
}  // namespace flowarrest
