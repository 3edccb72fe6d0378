// Stress-controlled runs from a dilute gas to their outcome: the paper's protocol at small N.
// These are the slowest tests of the suite (seconds each); longer checks belong to the
// validation campaigns.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/run.h"
#include "engine/run_config.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

struct StressRun {
  RunResult result;
  double applied_pressure;
};

StressRun run_stress(const std::string& name, long n, double mu_s, double ratio,
                     const std::string& dof, double duration_tc) {
  const std::string json = R"({"N": )" + std::to_string(n) + R"(, "seed": 5,
    "start": {"kind": "random", "phi": 0.1},
    "contact": {"mu_s": )" + std::to_string(mu_s) + R"(},
    "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": )" + std::to_string(ratio) +
                           R"(, "cell_dof": ")" + dof + R"("},
    "duration_tc": )" + std::to_string(duration_tc) + R"(, "sample_every": 200})";
  const auto dir = testing::scratch_dir("stress_" + name);
  StressRun r{run_to_directory(parse_run_config(json, name + ".json"), dir / "run"), 1e-4};
  std::filesystem::remove_all(dir);
  return r;
}

// The arrested mean stress equals the applied one in each component the cell controls.
void expect_stress_balance(const StressRun& r, double ratio, bool all_components) {
  const SteadyState& st = r.result.steady;
  const double pa = r.applied_pressure, tol = 0.01 * pa;
  EXPECT_NEAR(st["p"].mean, pa, tol);
  EXPECT_NEAR(st["sxy"].mean, -ratio * pa, tol);
  EXPECT_NEAR(st["sxz"].mean, 0, tol);
  EXPECT_NEAR(st["syz"].mean, 0, tol);
  if (all_components) {
    for (const char* c : {"sxx", "syy", "szz"}) EXPECT_NEAR(st[c].mean, pa, tol) << c;
  }
}

TEST(StressRuns, FrictionlessIsotropicCompressionJams) {
  const StressRun r = run_stress("iso_frictionless", 250, 0.0, 0.0, "all", 8000);
  ASSERT_EQ(r.result.outcome, Outcome::kArrest);
  expect_stress_balance(r, 0.0, true);
  const SteadyState& st = r.result.steady;
  EXPECT_LT(st["mu"].mean, 0.01);  // the deviatoric part is near zero
  // Random close packing of frictionless spheres, about 0.64 and isostatic Z = 6, with a
  // finite-size and finite-pressure spread at N = 250.
  EXPECT_GT(st["phi"].mean, 0.62);
  EXPECT_LT(st["phi"].mean, 0.66);
  EXPECT_GT(st["Z"].mean, 5.6);
  EXPECT_LT(st["Z"].mean, 6.3);
}

TEST(StressRuns, FrictionalIsotropicCompressionJamsLooser) {
  const StressRun r = run_stress("iso_frictional", 250, 0.3, 0.0, "all", 8000);
  ASSERT_EQ(r.result.outcome, Outcome::kArrest);
  expect_stress_balance(r, 0.0, true);
  const SteadyState& st = r.result.steady;
  EXPECT_LT(st["mu"].mean, 0.01);
  // mu_s = 0.3 jams near phi = 0.59 and Z = 4 (a little higher at p = 1e-4 than at 1e-5).
  EXPECT_GT(st["phi"].mean, 0.57);
  EXPECT_LT(st["phi"].mean, 0.61);
  EXPECT_GT(st["Z"].mean, 3.8);
  EXPECT_LT(st["Z"].mean, 4.7);
}

TEST(StressRuns, SmallStressRatioArrestsWithTheAppliedStress) {
  for (const char* dof : {"volume+shear", "all"}) {
    const StressRun r = run_stress(std::string("arrest_") + (dof[0] == 'a' ? "all" : "vs"), 300, 0.3, 0.1, dof, 6000);
    ASSERT_EQ(r.result.outcome, Outcome::kArrest) << dof;
    EXPECT_GT(r.result.arrest_time, 0);
    expect_stress_balance(r, 0.1, dof[0] == 'a');
    EXPECT_LT(r.result.steady["I"].mean, 1e-5);
  }
}

TEST(StressRuns, LargeStressRatioFlowsThroughFlips) {
  const StressRun r = run_stress("flow", 300, 0.3, 0.8, "volume+shear", 1500);
  EXPECT_EQ(r.result.outcome, Outcome::kFlow);
  EXPECT_GT(r.result.final.flips, 2);
  EXPECT_GT(r.result.steady["I"].mean, 1e-2);
  // In steady flow the contact stress ratio exceeds the applied 0.8 only by the kinetic part
  // the barostat also balances; it stays of the same order.
  EXPECT_GT(r.result.steady["mu"].mean, 0.6);
  EXPECT_LT(r.result.steady["mu"].mean, 1.1);
}

}  // namespace
}  // namespace flowarrest

namespace flowarrest {
namespace {

// A run whose dynamics fail stops early, names the reason, and its directory says "failed".
RunResult expect_recorded_failure(const RunConfig& config, const std::string& name, const std::string& reason) {
  const auto dir = testing::scratch_dir(name);
  const RunResult r = run_to_directory(config, dir / "run");
  EXPECT_EQ(r.outcome, Outcome::kFailed);
  EXPECT_NE(r.failure.find(reason), std::string::npos) << r.failure;
  EXPECT_LT(r.steps, config.steps);
  const std::string summary = testing::read_text(dir / "run" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos);
  EXPECT_NE(summary.find("\"outcome\": \"failed\""), std::string::npos);
  EXPECT_NE(summary.find(reason), std::string::npos);
  std::filesystem::remove_all(dir);
  return r;
}

// Twelve spheres compress into a cell thinner than twice the interaction range.
TEST(StressRuns, ACellTooThinFailsWithTheReason) {
  const RunConfig config = parse_run_config(R"({"N": 12, "start": {"kind": "random", "phi": 0.1},
      "protocol": {"kind": "stress", "pressure": 1e-4}, "duration_tc": 2000, "sample_every": 100})",
                                            "thin.json");
  expect_recorded_failure(config, "stress_thin", "cell too small");
}

// A shear stress beyond what frictionless spheres sustain in steady flow (tau_a/p_a = 1)
// blows the packing apart until the sheared cell is too thin: the failure says how dilute the
// packing had become, which tells it from a cell set up too small.
TEST(StressRuns, APackingBlownApartFailsSayingHowDiluteItWas) {
  const RunConfig config = parse_run_config(R"({"N": 200, "start": {"kind": "random", "phi": 0.1},
      "contact": {"mu_s": 0.0}, "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": 1.0},
      "duration_tc": 4000, "sample_every": 100})",
                                            "blown.json");
  const RunResult r = expect_recorded_failure(config, "stress_blown", "cell too small");
  const auto at = r.failure.find("; phi = ");
  ASSERT_NE(at, std::string::npos) << r.failure;
  EXPECT_LT(std::stod(r.failure.substr(at + 8)), 0.01) << r.failure;
}

// A cell far too light for its time step (below what configs accept) diverges within a few
// steps: the run is recorded as failed instead of aborting.
TEST(StressRuns, ADivergingCellFailsWithTheReason) {
  RunConfig config = parse_run_config(
      R"({"N": 200, "steps": 20000, "protocol": {"kind": "stress"}})", "diverged.json");
  std::get<StressControlled>(config.protocol).cell_mass = 1e-6;
  expect_recorded_failure(config, "stress_diverged", "diverged");
}

}  // namespace
}  // namespace flowarrest
