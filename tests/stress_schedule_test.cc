// Stress schedules (protocol.stages): a ramp's applied stress at every step, stage transitions
// at the right step in the time series and the summary, a stage ended by an arrest, a staged
// run resumed bit for bit from a mid-stage checkpoint, and bad stages refused.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/run.h"
#include "engine/run_config.h"
#include "engine/stress_schedule.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_text;

TEST(StressSchedule, RampsLinearlyFromWhereThePreviousStageEnded) {
  StressSchedule schedule({{10, {1e-4, 0.5}, false, StageEnd::kDuration},
                           {4, {2e-4, -0.3}, true, StageEnd::kDuration}},
                          {1e-4, 0.1});
  EXPECT_EQ(schedule.stage_last_step(), 10);
  EXPECT_EQ(schedule.stress_at(3).stress_ratio, 0.5);  // held
  schedule.end_stage(10);
  EXPECT_EQ(schedule.first_step(), 11);
  EXPECT_EQ(schedule.stage_last_step(), 14);
  for (long k = 1; k <= 4; ++k) {
    const double f = k / 4.0;
    EXPECT_DOUBLE_EQ(schedule.stress_at(10 + k).stress_ratio, 0.5 * (1 - f) - 0.3 * f) << k;
    EXPECT_DOUBLE_EQ(schedule.stress_at(10 + k).pressure, 1e-4 * (1 - f) + 2e-4 * f) << k;
  }
  EXPECT_EQ(schedule.stress_at(14).stress_ratio, -0.3);  // the target exactly at the end
  EXPECT_EQ(schedule.stress_at(14).pressure, 2e-4);
  // A ramp cut short by an event hands the next stage the stress applied then.
  StressSchedule cut({{4, {1e-4, 0.9}, true, StageEnd::kArrest}, {2, {1e-4, 0.9}, false, StageEnd::kDuration}},
                     {1e-4, 0.1});
  cut.end_stage(2);
  EXPECT_DOUBLE_EQ(cut.stage_start().stress_ratio, 0.1 * 0.5 + 0.9 * 0.5);
  cut.end_stage(4);
  EXPECT_TRUE(cut.finished());
}

const char* kStaged = R"({"N": 200, "seed": 2, "contact": {"mu_s": 0.3}, "sample_every": 100,
  "start": {"kind": "random", "phi": 0.1},
  "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": 0.1,
    "stages": [{"steps": 25050, "stress_ratio": 0.5},
               {"steps": 5000, "ramp": true, "stress_ratio": -0.2, "pressure": 2e-4},
               {"steps": 3000}]}})";

struct Row {
  long step;
  long stage;
  double p_a, ratio_a;
};

std::vector<Row> stage_rows(const fs::path& run_dir) {
  std::istringstream series(read_text(run_dir / "timeseries.csv"));
  std::string line;
  std::getline(series, line);
  EXPECT_NE(line.find(",neighbor_builds,stage,p_a,stress_ratio_a"), std::string::npos) << line;
  std::vector<Row> rows;
  while (std::getline(series, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    const std::size_t n = cells.size();
    rows.push_back({std::stol(cells[0]), std::stol(cells[n - 3]), std::stod(cells[n - 2]), std::stod(cells[n - 1])});
  }
  return rows;
}

TEST(StagedRun, StagesChangeAtTheirStepsWithTheRampsStress) {
  const fs::path dir = testing::scratch_dir("staged_transitions");
  const RunResult r = run_to_directory(parse_run_config(kStaged, "staged.json"), dir / "out");
  EXPECT_EQ(r.steps, 25050 + 5000 + 3000);
  const auto rows = stage_rows(dir / "out");
  bool saw_stage_end = false;
  for (const Row& row : rows) {
    const long expected_stage = row.step <= 25050 ? 0 : row.step <= 30050 ? 1 : 2;
    EXPECT_EQ(row.stage, expected_stage) << "step " << row.step;
    if (row.step == 0) {
      EXPECT_EQ(row.ratio_a, 0.1);  // the protocol's own stress, before any stage's step
    } else if (expected_stage == 0) {
      EXPECT_EQ(row.ratio_a, 0.5);
    } else if (expected_stage == 1) {
      const double f = static_cast<double>(row.step - 25050) / 5000;
      EXPECT_DOUBLE_EQ(row.ratio_a, 0.5 * (1 - f) - 0.2 * f) << row.step;
      EXPECT_DOUBLE_EQ(row.p_a, 1e-4 * (1 - f) + 2e-4 * f) << row.step;
    } else {
      EXPECT_EQ(row.ratio_a, -0.2);  // held where the ramp ended
      EXPECT_EQ(row.p_a, 2e-4);
    }
    saw_stage_end = saw_stage_end || row.step == 25050;  // a stage's last step is sampled
  }
  EXPECT_TRUE(saw_stage_end);
  const json summary = json::parse(read_text(dir / "out" / "summary.json"));
  ASSERT_EQ(summary["stages"].size(), 3u);
  const json& ramp = summary["stages"][1];
  EXPECT_EQ(ramp["first_step"], 25051);
  EXPECT_EQ(ramp["last_step"], 30050);
  EXPECT_EQ(ramp["ended_by"], "duration");
  EXPECT_EQ(ramp["applied_at_end"]["stress_ratio"], -0.2);
  EXPECT_DOUBLE_EQ(ramp["from_tc"].get<double>(), 25050 * 0.02);
  EXPECT_EQ(summary["stages"][2]["first_step"], 30051);
  EXPECT_EQ(summary["outcome"], summary["stages"][2]["outcome"]);  // the run's is its last stage's
  fs::remove_all(dir);
}

// Held at tau_a/p_a = 0.1 the packing arrests: the stage ends there, long before its 2 10^5
// steps, and the step-up that follows starts at the next step, on its own clock.
TEST(StagedRun, AStageEndsAtArrestAndTheNextStartsThere) {
  const fs::path dir = testing::scratch_dir("staged_arrest");
  const char* text = R"({"N": 200, "seed": 2, "contact": {"mu_s": 0.3}, "sample_every": 100,
    "start": {"kind": "random", "phi": 0.1},
    "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": 0.1,
      "stages": [{"steps": 200000, "until": "arrest"}, {"steps": 20000, "stress_ratio": 0.6}]}})";
  const RunResult r = run_to_directory(parse_run_config(text, "arrest.json"), dir / "out");
  const json summary = json::parse(read_text(dir / "out" / "summary.json"));
  ASSERT_EQ(summary["stages"].size(), 2u);
  const json& first = summary["stages"][0];
  EXPECT_EQ(first["ended_by"], "arrest");
  EXPECT_EQ(first["outcome"], "arrest");
  const long arrested_at = first["last_step"];
  EXPECT_LT(arrested_at, 200000);
  EXPECT_EQ(arrested_at % 100, 0);  // arrest is judged at samples
  // Confirmed confirmation_tc (200 t_c) after the arrest began, on the stage's own clock.
  EXPECT_NEAR(first["to_tc"].get<double>() - first["t_arrest_tc"].get<double>(), 200, 2);
  const json& second = summary["stages"][1];
  EXPECT_EQ(second["first_step"], arrested_at + 1);
  EXPECT_EQ(second["last_step"], arrested_at + 20000);
  EXPECT_EQ(r.steps, arrested_at + 20000);
  EXPECT_EQ(second["outcome"], "flow");
  fs::remove_all(dir);
}

// A flow at tau_a/p_a = 0.6 is steady long before 2 10^5 steps: the stage ends at the first
// sample that shows it, but not before outcome.confirmation_tc (200 t_c = 10^4 steps).
TEST(StagedRun, AStageEndsAtSteadyFlowOnceItHasLastedTheConfirmation) {
  const fs::path dir = testing::scratch_dir("staged_steady_flow");
  const char* text = R"({"N": 200, "seed": 2, "contact": {"mu_s": 0.3}, "sample_every": 100,
    "start": {"kind": "random", "phi": 0.1},
    "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": 0.6,
      "stages": [{"steps": 200000, "until": "steady_flow"}, {"steps": 1000, "stress_ratio": 0.1}]}})";
  run_to_directory(parse_run_config(text, "steady.json"), dir / "out");
  const json summary = json::parse(read_text(dir / "out" / "summary.json"));
  const json& first = summary["stages"][0];
  EXPECT_EQ(first["ended_by"], "steady_flow");
  EXPECT_EQ(first["outcome"], "flow");
  EXPECT_GE(first["last_step"].get<long>(), 10000);
  EXPECT_LT(first["last_step"].get<long>(), 200000);
  EXPECT_EQ(summary["stages"][1]["first_step"], first["last_step"].get<long>() + 1);
  fs::remove_all(dir);
}

// Stopped mid-ramp and resumed, a staged run writes the same bytes as an uninterrupted one.
TEST(StagedRun, ResumesBitIdenticallyFromAMidStageCheckpoint) {
  const RunConfig config = parse_run_config(kStaged, "staged.json");
  const fs::path dir = testing::scratch_dir("staged_resume");
  run_to_directory(config, dir / "straight");
  std::atomic<bool> stop{false};
  RunOptions options;
  options.stop_requested = &stop;
  options.on_step = [&](long step) { stop = step >= 27777; };
  ASSERT_TRUE(run_to_directory(config, dir / "resumed", options).interrupted);
  RunOptions resume;
  resume.resume = true;
  run_to_directory(config, dir / "resumed", resume);
  for (const char* file : {"timeseries.csv", "config.json", "final_state.bin"}) {
    EXPECT_TRUE(read_text(dir / "straight" / file) == read_text(dir / "resumed" / file)) << file << " differs";
  }
  auto summary = [&](const char* name) {
    json j = json::parse(read_text(dir / name / "summary.json"));
    for (const char* key : {"wall_seconds", "particle_steps_per_second", "memory_bytes_per_particle"}) j.erase(key);
    return j;
  };
  EXPECT_EQ(summary("straight"), summary("resumed"));
  fs::remove_all(dir);
}

// The resolved config parses back to the same run.
TEST(StagedRun, ResolvedConfigRoundTrips) {
  const RunConfig config = parse_run_config(kStaged, "staged.json");
  const json resolved = to_json(config);
  EXPECT_FALSE(resolved.contains("steps"));
  ASSERT_EQ(resolved["protocol"]["stages"].size(), 3u);
  EXPECT_EQ(to_json(parse_run_config(resolved.dump(), "resolved.json")), resolved);
}

struct BadStages {
  std::string name, protocol, top, field;
};
void PrintTo(const BadStages& b, std::ostream* os) { *os << b.name; }

class BadStagesTest : public ::testing::TestWithParam<BadStages> {};

TEST_P(BadStagesTest, NamesTheField) {
  const BadStages& b = GetParam();
  const std::string text = R"({"protocol": )" + b.protocol + b.top + "}";
  try {
    parse_run_config(text, "bad.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), b.field) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Stages, BadStagesTest,
    ::testing::Values(
        BadStages{"OnNve", R"({"kind": "nve", "stages": [{"steps": 10}]})", "", "protocol.stages"},
        BadStages{"NotAnArray", R"({"kind": "stress", "stages": {"steps": 10}})", "", "protocol.stages"},
        BadStages{"Empty", R"({"kind": "stress", "stages": []})", "", "protocol.stages"},
        BadStages{"NoLength", R"({"kind": "stress", "stages": [{"stress_ratio": 0.2}]})", "",
                  "protocol.stages[0].duration_tc"},
        BadStages{"ZeroLength", R"({"kind": "stress", "stages": [{"steps": 0}]})", "", "protocol.stages[0].steps"},
        BadStages{"BothLengths", R"({"kind": "stress", "stages": [{"steps": 5, "duration_tc": 1}]})", "",
                  "protocol.stages[0].duration_tc"},
        BadStages{"UnknownUntil", R"({"kind": "stress", "stages": [{"steps": 5, "until": "jam"}]})", "",
                  "protocol.stages[0].until"},
        BadStages{"UnknownField", R"({"kind": "stress", "stages": [{"steps": 5}, {"steps": 5, "rmap": true}]})", "",
                  "protocol.stages[1].rmap"},
        BadStages{"PressureOutOfRange", R"({"kind": "stress", "stages": [{"steps": 5, "pressure": 2}]})", "",
                  "protocol.stages[0].pressure"},
        BadStages{"RatioOutOfRange", R"({"kind": "stress", "stages": [{"steps": 5, "stress_ratio": -11}]})", "",
                  "protocol.stages[0].stress_ratio"},
        BadStages{"StepsBeside", R"({"kind": "stress", "stages": [{"steps": 5}]})", R"(, "steps": 10)", "steps"},
        BadStages{"DurationBeside", R"({"kind": "stress", "stages": [{"steps": 5}]})", R"(, "duration_tc": 10)",
                  "duration_tc"}),
    [](const auto& info) { return info.param.name; });

class StagedCli : public testing::CliScratchTest {
 protected:
  StagedCli() : CliScratchTest("staged_cli") {}
};

TEST_F(StagedCli, BadStageIsOneLineAndExitTwo) {
  const fs::path config = write_config("bad.json", R"({"protocol": {"kind": "stress", "stages": [{"steps": 5, "until": "jam"}]}})");
  const auto r = run_cli({"run", config.string(), "--out", (dir_ / "out").string()});
  testing::expect_usage_error(r, {config.string(), "protocol.stages[0].until", "\"arrest\""});
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(StagedCli, RunPrintsEachStage) {
  const fs::path config = write_config("staged.json", R"({"N": 200, "seed": 2, "sample_every": 100,
    "protocol": {"kind": "stress", "stress_ratio": 0.5,
      "stages": [{"steps": 2000}, {"steps": 1000, "ramp": true, "stress_ratio": -0.5}]}})");
  const auto r = run_cli({"run", config.string(), "--out", (dir_ / "out").string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\n  0: t = 0 .. 40 t_c, p_a = 0.0001, tau_a/p_a = 0.5: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\n  1: t = 40 .. 60 t_c, p_a = 0.0001, tau_a/p_a = -0.5 (ramped): "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(ended by duration)\nthe last stage's outcome: "), std::string::npos) << r.out;
}

}  // namespace
}  // namespace flowarrest
