// The protocol paths' report: a^c/Z of each path's arrested states against a reference line,
// the transient after a reversal, and `report paths` end to end with its refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "db/store.h"
#include "reports/path_fabric.h"
#include "reports/path_transient.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using reports::PathState;

// An arrested state with a^c/Z = 0.01 + 0.25 mu + shift (Z = 4).
PathState arrested(const std::string& path, double mu_s, double mu, double shift) {
  PathState s;
  s.path = path, s.mu_s = mu_s, s.pressure = 1e-4, s.n = 2000, s.stress_ratio = mu;
  s.arrested = true, s.mu = mu, s.z = 4, s.ac = 4 * (0.01 + 0.25 * mu + shift);
  return s;
}

std::vector<PathState> states(double start_up_shift, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<PathState> out;
  for (double mu = 0.05; mu < 0.36; mu += 0.05) out.push_back(arrested("dilute", 0.3, mu, noise(rng)));
  for (double mu = 0.1; mu < 0.36; mu += 0.05) out.push_back(arrested("start-up", 0.3, mu, start_up_shift + noise(rng)));
  out.push_back(arrested("dilute", 0.1, 0.2, 0));  // a boundary the other path does not have
  PathState flowing = arrested("start-up", 0.3, 0.5, 0);
  flowing.arrested = false, flowing.ac = 4;
  out.push_back(flowing);
  return out;
}

TEST(PathFabric, APathOnTheReferenceLineAndOneOffIt) {
  std::mt19937_64 rng(7);
  const auto on = reports::build_path_fabric_table(states(0.0, rng), {"dilute", "start-up"});
  ASSERT_EQ(on.rows.size(), 2u) << "mu_s = 0.1 has only the reference";
  EXPECT_EQ(on.rows[0].path, "dilute");
  ASSERT_TRUE(on.rows[0].line);
  EXPECT_NEAR(on.rows[0].line->slope, 0.25, 0.03);
  EXPECT_EQ(on.rows[1].arrested, 6);
  EXPECT_EQ(on.rows[1].flowing, 1);
  ASSERT_TRUE(on.rows[1].offset);
  EXPECT_LT(on.rows[1].offset->low95, 0.0);
  EXPECT_GT(on.rows[1].offset->high95, 0.0);
  EXPECT_NE(reports::render_path_fabric_markdown(on).find("| on the reference line |"), std::string::npos);

  const auto off = reports::build_path_fabric_table(states(-0.02, rng), {"dilute", "start-up"});
  ASSERT_TRUE(off.rows[1].offset);
  EXPECT_NEAR(off.rows[1].offset->offset, -0.02, 4 * off.rows[1].offset->error);
  EXPECT_LT(off.rows[1].offset->high95, 0.0);
  EXPECT_NE(reports::render_path_fabric_markdown(off).find("off the line by -0.02"), std::string::npos);
  const std::string csv = reports::render_path_fabric_csv(off);
  EXPECT_EQ(csv.rfind("path,mu_s,p_a,N,arrested,flowing,intercept,slope,slope_error,offset,offset_error,low95,high95\n", 0), 0u);
  EXPECT_FALSE(reports::path_fabric_plot(states(0.0, rng), on).script.empty());
}

TEST(PathFabric, AReferenceWithoutStatesIsRefused) {
  std::mt19937_64 rng(7);
  EXPECT_THROW(reports::build_path_fabric_table(states(0.0, rng), {"nowhere", "start-up"}), std::invalid_argument);
  EXPECT_THROW(reports::build_path_fabric_table(states(0.0, rng), {}), std::invalid_argument);
}

reports::TransientRun reversal(double stress_ratio, std::int64_t seed, double turn_at) {
  reports::TransientRun run;
  run.mu_s = 0.3, run.stress_ratio = stress_ratio, run.seed = seed, run.outcome = "flow";
  // The fabric's shear component goes linearly from -0.5 to +0.5 over a strain of 2 turn_at.
  for (int k = 0; k <= 40; ++k) {
    const double strain = 0.1 * turn_at * k;
    run.points.push_back({1.0 * k, strain, 0.5, std::min(0.5, -0.5 + 0.5 * strain / turn_at), 0.58});
  }
  return run;
}

// A packing that runs on the old way first: the turning strain counts from where it turned back.
TEST(PathTransient, TheTurningStrainCountsFromThePackingsTurningPoint) {
  reports::TransientRun run = reversal(-0.5, 1, 0.4);
  for (auto& p : run.points) p.strain = (p.strain - 0.4) * (p.strain - 0.4) - 0.16;
  // strain' = (g - 0.4)^2 - 0.16 goes down to -0.16 at g = 0.4, where the fabric crosses zero.
  EXPECT_NEAR(run.backward_strain(), 0.16, 1e-12);
  const auto turn = run.fabric_reversal_strain();
  ASSERT_TRUE(turn);
  EXPECT_NEAR(*turn, 0.0, 1e-12) << "the fabric turned right where the packing did";
}

TEST(PathTransient, TheFabricTurnsWhereItCrossesZero) {
  EXPECT_NEAR(*reversal(-0.5, 1, 0.37).fabric_reversal_strain(), 0.37, 1e-12);
  reports::TransientRun held = reversal(-0.2, 1, 0.37);
  for (auto& p : held.points) p.shear_fabric = -0.4;
  held.outcome = "arrest";
  EXPECT_FALSE(held.fabric_reversal_strain());

  const auto rows = reports::build_transient_table({held, reversal(-0.5, 1, 0.3), reversal(-0.5, 2, 0.5)});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].arrested, 1);
  EXPECT_EQ(rows[0].reversed, 0);
  EXPECT_EQ(rows[1].runs, 2);
  EXPECT_EQ(rows[1].reversed, 2);
  EXPECT_NEAR(*rows[1].reversal_strain, 0.4, 1e-12);
  EXPECT_NEAR(*rows[1].reversal_strain_sd, std::sqrt(0.02), 1e-12);
  EXPECT_NE(reports::render_transient_markdown(rows).find("| 0.3 | -0.2 | 1 | 1 | 0 | 0 | 0 | never |"), std::string::npos)
      << reports::render_transient_markdown(rows);
}

// A reversed run read back from the database: strain, stress and fabric along its own shear.
class PathsCli : public testing::CliScratchTest {
 protected:
  PathsCli() : CliScratchTest("paths_cli") {
    db::Store store = db::Store::open(db());
    const auto campaign = store.create_or_get_campaign("reversal", "{}");
    const auto id = store.add_run(campaign, "a", "{}", {0.3, -0.5, 1e-4, 2000, 1}).first;
    db::ResultRecord result;
    result.outcome = "flow";
    result.measured.assign(db::kMeasuredNames.size(), {0.5, 0.01});
    result.summary_json = "{}";
    std::vector<db::TimeseriesPoint> series;
    for (int k = 0; k <= 10; ++k) {  // reversed: strain and sxy's sign follow tau_a < 0
      const double strain = -0.1 * k, axy = -0.5 + 0.1 * k;  // A_xy from -0.5 (the parent's) to +0.5
      series.push_back({1.0 * k, 0.58, 0.5, 1e-4, 1e-3, 1e-2, 4.0, strain, 5e-5, axy, std::abs(axy)});
    }
    store.mark_running(id, "host", 1);
    store.mark_done(id, result, series);
    store.replace_critical_values(campaign, {{0.3, 1e-4, 2000, "mu_c", 0.36, 0.01, "", ""}});
  }
  std::string db() const { return (dir_ / "p.sqlite").string(); }
};

TEST_F(PathsCli, WritesTheTransientAndRefusesBadRequests) {
  const fs::path out = dir_ / "report";
  const auto r = run_cli({"report", "paths", "--db", db(), "--reversal", "reversal", "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string table = testing::read_text(out / "transient_reversal.md");
  // Along the run's own (negative) shear: strain 0 to 1, the stress ratio -s_xy/p times -1 =
  // +0.5, and the fabric's shear component -A_xy times -1 from -0.5 (the parent's direction)
  // to +0.5, turning at strain 0.5.
  EXPECT_NE(table.find("| 0.3 | -0.5 | 1 | 0 | 1 | 0 | 1 | 0.5 | 0.500 | 0.500 |"), std::string::npos) << table;
  EXPECT_TRUE(fs::exists(out / "transient_reversal.svg"));
  EXPECT_TRUE(fs::exists(out / "transient_reversal.csv"));
  const auto h = run_cli({"report", "paths", "--db", db(), "--stop", "reversal", "--start", "reversal", "--estimate", "bracket",
                          "--out", out.string()});
  ASSERT_EQ(h.status, 0) << h.err;
  EXPECT_NE(testing::read_text(out / "hysteresis_reversal.md").find("| 0.000 ± 0.014 |"), std::string::npos)
      << testing::read_text(out / "hysteresis_reversal.md");
  EXPECT_TRUE(fs::exists(out / "hysteresis_reversal.svg"));

  testing::expect_usage_error(run_cli({"report", "paths", "--db", db(), "--out", out.string()}), {"nothing to report"});
  testing::expect_usage_error(run_cli({"report", "paths", "--db", db(), "--stop", "reversal", "--out", out.string()}),
                              {"--stop and --start go together: 1 --stop for 0 --start"});
  testing::expect_usage_error(run_cli({"report", "paths", "--db", db(), "--path", "dilute=", "--out", out.string()}),
                              {"--path", "LABEL=CAMPAIGN"});
  testing::expect_usage_error(run_cli({"report", "paths", "--db", db(), "--reversal", "nope", "--out", out.string()}),
                              {"nope"});
  testing::expect_usage_error(
      run_cli({"report", "paths", "--db", (dir_ / "missing.sqlite").string(), "--reversal", "x", "--out", out.string()}),
      {"no such database"});
}

}  // namespace
}  // namespace flowarrest
