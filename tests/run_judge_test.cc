// RunJudge: the verdict and the steady-state windows on synthetic series, checkpointing, the
// JSON it gives summary.json, and a real run's summary being what the judge says of its
// time series.
#include "engine/run_judge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/internal/binary_io.h"
#include "engine/run.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

using nlohmann::json;

// A stress-controlled config with the default criteria (I_arrest 1e-5, smoothing 50 t_c,
// confirmation 200 t_c, flow_window_from 0.5, 10 blocks) at p_a = 1e-4.
RunConfig stress_config(bool stop_at_arrest = true) {
  return parse_run_config(std::string(R"({"protocol": {"kind": "stress", "pressure": 1e-4},
                                          "outcome": {"stop_at_arrest": )") +
                              (stop_at_arrest ? "true" : "false") + "}}",
                          "judge.json");
}

const double kTc = collision_time(ContactParams{});

// The strain rate whose inertial number at p_a = 1e-4 is I.
double strain_rate_for(double inertial) { return inertial / std::sqrt(kUnitDensity / 1e-4); }

// One sample a collision time with the inertial number I(t_c) and phi = 0.5 + t / 1e4 (in
// t_c), fed until the judge asks to stop or t_max; returns the last time fed.
double feed(RunJudge& judge, const std::function<double(double)>& inertial, double t_max,
            double t_from = 0) {
  double t = t_from;
  for (; t <= t_max; t += 1) {
    Sample s;
    s.time = t * kTc;
    s.strain_rate = strain_rate_for(inertial(t));
    s.phi = 0.5 + t / 1e4;
    s.pressure = 1e-4;
    judge.add(s);
    if (judge.stop_early()) return t;
  }
  return t - 1;
}

double flow_then_stop(double t) { return t < 300 ? 1e-2 : 1e-8; }

TEST(RunJudge, ArrestIsJudgedOverThePlateau) {
  RunJudge judge(stress_config());
  const double t_end = feed(judge, flow_then_stop, 5000);
  // Below 1e-5 once the 50 t_c window has passed t = 300, confirmed 200 t_c later.
  EXPECT_NEAR(t_end, 350 + 200, 2);
  const Judgement j = judge.judge(t_end * kTc, false);
  ASSERT_EQ(j.outcome, Outcome::kArrest);
  EXPECT_NEAR(j.arrest_time / kTc, 350, 2);
  EXPECT_EQ(j.steady.t_from, j.arrest_time);
  EXPECT_EQ(j.steady.t_to, t_end * kTc);
  // phi rises linearly: its mean is its value at the window's middle.
  const double middle = (j.arrest_time / kTc + t_end) / 2;
  EXPECT_NEAR(j.steady["phi"].mean, 0.5 + middle / 1e4, 1e-4 / 2);
  EXPECT_NEAR(j.steady["I"].mean, 0, 1e-12) << "the samples' own I is not set here";
}

TEST(RunJudge, WithoutStopAtArrestTheRunGoesOn) {
  RunJudge judge(stress_config(false));
  EXPECT_EQ(feed(judge, flow_then_stop, 3000), 3000);
  EXPECT_TRUE(judge.arrest_confirmed());
  const Judgement j = judge.judge(3000 * kTc, false);
  EXPECT_EQ(j.outcome, Outcome::kArrest);
  EXPECT_EQ(j.steady.t_to, 3000 * kTc);
}

TEST(RunJudge, FlowIsJudgedOverTheWindowFromFlowWindowFrom) {
  RunJudge judge(stress_config());
  const double t_end = feed(judge, [](double) { return 3e-3; }, 2000);
  EXPECT_EQ(t_end, 2000);
  const Judgement j = judge.judge(t_end * kTc, false);
  EXPECT_EQ(j.outcome, Outcome::kFlow);
  EXPECT_EQ(j.arrest_time, -1);
  EXPECT_DOUBLE_EQ(j.steady.t_from, 0.5 * 2000 * kTc);
  EXPECT_EQ(j.steady.blocks, 10);
  EXPECT_NEAR(j.steady["phi"].mean, 0.5 + 1500 / 1e4, 1e-4 / 2);
  EXPECT_NEAR(j.steady["gdot"].mean, strain_rate_for(3e-3), 1e-12 * strain_rate_for(3e-3));
}

TEST(RunJudge, AFailedRunIsFailedOverTheFlowWindow) {
  RunJudge judge(stress_config());
  feed(judge, [](double) { return 3e-3; }, 999);
  const Judgement j = judge.judge(1000 * kTc, true);
  EXPECT_EQ(j.outcome, Outcome::kFailed);
  EXPECT_DOUBLE_EQ(j.steady.t_from, 500 * kTc);
}

TEST(RunJudge, OnlyStressControlledRunsAreJudged) {
  EXPECT_THROW(RunJudge(parse_run_config(R"({"protocol": {"kind": "nve"}})", "nve.json")),
               std::invalid_argument);
}

TEST(RunJudge, ARestoredJudgeGoesOnAsTheOriginal) {
  RunJudge whole(stress_config());
  RunJudge first(stress_config());
  feed(whole, flow_then_stop, 5000);
  feed(first, flow_then_stop, 200);
  engine::internal::BinaryWriter w;
  first.save(w);
  RunJudge second(stress_config());
  engine::internal::BinaryReader r(w.bytes());
  second.restore(r);
  EXPECT_TRUE(r.at_end());
  const double t_end = feed(second, flow_then_stop, 5000, 201);
  EXPECT_EQ(judgement_json(second.judge(t_end * kTc, false), kTc),
            judgement_json(whole.judge(t_end * kTc, false), kTc));
}

TEST(RunJudge, JsonHasTheSummaryKeys) {
  RunJudge judge(stress_config());
  const double t_end = feed(judge, flow_then_stop, 5000);
  const Judgement arrested = judge.judge(t_end * kTc, false);
  const json j = judgement_json(arrested, kTc);
  EXPECT_EQ(j.at("outcome"), "arrest");
  EXPECT_DOUBLE_EQ(j.at("t_arrest_tc").get<double>(), arrested.arrest_time / kTc);
  const json& steady = j.at("steady_state");
  EXPECT_DOUBLE_EQ(steady.at("window_tc")[1].get<double>(), t_end);
  EXPECT_EQ(steady.at("samples"), arrested.steady.samples);
  EXPECT_EQ(steady.at("means").size(), kSteadyObservables.size());
  EXPECT_EQ(steady.at("means").at("phi").at("mean"), arrested.steady["phi"].mean);
  EXPECT_EQ(steady.at("means").at("phi").at("error"), arrested.steady["phi"].error);
  Judgement flowing = arrested;
  flowing.outcome = Outcome::kFlow;
  flowing.arrest_time = -1;
  EXPECT_TRUE(judgement_json(flowing, kTc).at("t_arrest_tc").is_null());
}

TEST(RunJudge, DynamicsFailures) {
  Sample s;
  s.volume = 1;
  s.phi = 0.5;
  EXPECT_FALSE(dynamics_failure(s));
  s.phi = 1.2;
  EXPECT_NE(dynamics_failure(s).value_or("").find("collapsed"), std::string::npos);
  s.phi = 0.5;
  s.xy = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(dynamics_failure(s).value_or("").find("diverged"), std::string::npos);
}

// A run's time series as samples: every column the judge reads.
std::vector<Sample> samples_of(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> column;
  {
    std::istringstream header(line);
    std::size_t k = 0;
    for (std::string name; std::getline(header, name, ',');) column[name] = k++;
  }
  std::vector<Sample> samples;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream row(line);
    for (std::string field; std::getline(row, field, ',');) v.push_back(std::stod(field));
    auto at = [&](const char* name) { return v.at(column.at(name)); };
    auto tensor = [&](const char* p) {
      const std::string s(p);
      Mat3 t;
      t << at((s + "xx").c_str()), at((s + "xy").c_str()), at((s + "xz").c_str()),
          at((s + "xy").c_str()), at((s + "yy").c_str()), at((s + "yz").c_str()),
          at((s + "xz").c_str()), at((s + "yz").c_str()), at((s + "zz").c_str());
      return t;
    };
    Sample s;
    s.time = at("time");
    s.phi = at("phi");
    s.volume = at("volume");
    s.stress = tensor("s");
    s.pressure = at("p");
    s.shear_stress = at("tau");
    s.stress_ratio = at("mu");
    s.coordination = at("Z");
    s.fabric = tensor("A");
    s.fabric_anisotropy = at("ac");
    s.strain_rate = at("gdot");
    s.inertial_number = at("I");
    s.kinetic_translational = at("ke_trans");
    s.kinetic_rotational = at("ke_rot");
    s.xy = at("xy");
    samples.push_back(s);
  }
  return samples;
}

// The verdict in summary.json is the judge's verdict on the time series the run wrote (its
// numbers have 17 digits, so they come back exactly): the run and analyze-lammps share it.
TEST(RunJudge, ARunsSummaryIsTheJudgementOfItsTimeSeries) {
  const RunConfig config = parse_run_config(R"({"N": 300, "seed": 2,
      "start": {"kind": "random", "phi": 0.3},
      "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": 0.1},
      "outcome": {"smoothing_tc": 10, "confirmation_tc": 20, "arrest_inertial_number": 1e-4},
      "duration_tc": 600, "sample_every": 50})",
                                            "judged_run.json");
  const auto dir = testing::scratch_dir("run_judge");
  run_to_directory(config, dir / "run");
  std::ifstream summary_file(dir / "run" / "summary.json");
  const json summary = json::parse(summary_file);
  ASSERT_EQ(summary.at("outcome"), "arrest") << "the case is chosen to arrest early";

  RunJudge judge(config);
  double t_end = 0;
  for (const Sample& s : samples_of(dir / "run" / "timeseries.csv")) {
    t_end = s.time;
    ASSERT_FALSE(dynamics_failure(s));
    judge.add(s);
    if (judge.stop_early()) break;
  }
  const json judged = judgement_json(judge.judge(t_end, false), judge.collision_time());
  EXPECT_EQ(judged.at("outcome"), summary.at("outcome"));
  EXPECT_EQ(judged.at("t_arrest_tc"), summary.at("t_arrest_tc"));
  EXPECT_EQ(judged.at("steady_state"), summary.at("steady_state"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace flowarrest
