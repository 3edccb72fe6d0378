// `flowarrest analyze-lammps` on the real LAMMPS log of tests/lammps (an arresting run made
// by bench/lammps/in.crosscheck), and its bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/thermo_samples.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CliResult;
using testing::expect_usage_error;
using testing::read_text;
using testing::write_text;

const std::string kLog = testing::source_path("tests/lammps/log.crosscheck");
const std::string kConfig = testing::source_path("tests/lammps/crosscheck.json");

// The 1-based line of the first occurrence of `fragment` in `text`.
long line_of(const std::string& text, const std::string& fragment) {
  const auto at = text.find(fragment);
  return at == std::string::npos ? -1 : 1 + std::count(text.begin(), text.begin() + at, '\n');
}

class AnalyzeLammpsCliTest : public testing::CliScratchTest {
 protected:
  AnalyzeLammpsCliTest() : CliScratchTest("analyze_cli") {}
  // The fixture's config with `changes` merged in, written into the scratch directory.
  std::string config_with(const json& changes) const {
    json config = json::parse(read_text(kConfig));
    config.merge_patch(changes);
    write_text(dir_ / "config.json", config.dump());
    return (dir_ / "config.json").string();
  }
  // The fixture log with one edit, written into the scratch directory.
  std::string log_with(const std::string& from, const std::string& to) const {
    std::string text = read_text(kLog);
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    write_text(dir_ / "edited.log", text);
    return (dir_ / "edited.log").string();
  }
};

TEST_F(AnalyzeLammpsCliTest, HelpNamesTheColumnsAndOptions) {
  const CliResult r = run_cli({"analyze-lammps", "--help"});
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* column : kThermoSampleColumns) {
    EXPECT_NE(r.out.find(column), std::string::npos) << column << " missing from:\n" << r.out;
  }
  for (const char* option : {"LOG", "--config", "--out", "in.crosscheck"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option << " missing from:\n" << r.out;
  }
}

// The fixture arrests under tau_a/p_a = 0.1: the judge stops reading at the confirmed arrest,
// as a flowarrest run stops there, and averages over the plateau, where the contact stress
// ratio is the applied one and the packing is a frictional one at mu_s = 0.3.
TEST_F(AnalyzeLammpsCliTest, JudgesTheRealLogAsARun) {
  const fs::path out = dir_ / "verdict.json";
  const CliResult r = run_cli({"analyze-lammps", kLog, "--config", kConfig, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json v = json::parse(read_text(out));
  ASSERT_EQ(v.at("outcome"), "arrest");
  const double t_arrest = v.at("t_arrest_tc").get<double>();
  EXPECT_GT(t_arrest, 100);
  const json& steady = v.at("steady_state");
  EXPECT_EQ(steady.at("window_tc")[0].get<double>(), t_arrest);
  // Confirmed 200 t_c after it began; the next row (every 5 t_c) is the last one judged.
  EXPECT_NEAR(v.at("t_end_tc").get<double>(), t_arrest + 200, 5.01);
  EXPECT_EQ(v.at("thermo_rows"), 201);
  EXPECT_LT(v.at("samples_judged").get<long>(), 201);
  EXPECT_EQ(v.at("flip_intervals_skipped"), 0);
  const json& means = steady.at("means");
  EXPECT_NEAR(means.at("mu").at("mean").get<double>(), 0.1, 0.005);
  EXPECT_NEAR(means.at("p").at("mean").get<double>(), 1e-4, 1e-6);
  EXPECT_GT(means.at("phi").at("mean").get<double>(), 0.58);
  EXPECT_LT(means.at("phi").at("mean").get<double>(), 0.60);
  EXPECT_GT(means.at("Z").at("mean").get<double>(), 3.8);
  EXPECT_LT(means.at("Z").at("mean").get<double>(), 4.4);
  EXPECT_LT(means.at("I").at("mean").get<double>(), 1e-5);
  for (const char* absent : kObservablesNotInThermo) EXPECT_TRUE(means.at(absent).is_null()) << absent;
  // Printed as `flowarrest run` prints its verdict, without what a log does not hold.
  EXPECT_NE(r.out.find("outcome: arrest at t = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  steady state over t = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\n    phi  = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\n    Z    = "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("    ac   = "), std::string::npos) << r.out;
}

TEST_F(AnalyzeLammpsCliTest, WithoutStopAtArrestTheWholeLogIsJudged) {
  const std::string config = config_with({{"outcome", {{"stop_at_arrest", false}}}});
  const fs::path out = dir_ / "verdict.json";
  ASSERT_EQ(run_cli({"analyze-lammps", kLog, "--config", config, "--out", out.string()}).status, 0);
  const json v = json::parse(read_text(out));
  EXPECT_EQ(v.at("outcome"), "arrest");
  EXPECT_EQ(v.at("samples_judged"), 201);
  EXPECT_DOUBLE_EQ(v.at("t_end_tc").get<double>(), 1000);
}

TEST_F(AnalyzeLammpsCliTest, AMissingColumnNamesFileAndColumn) {
  // The header, not the echoed thermo_style command: the header ends in a blank.
  const std::string log = log_with("v_phi v_z \n", "v_phi v_zz \n");
  expect_usage_error(run_cli({"analyze-lammps", log, "--config", kConfig}),
                     {log + ":" + std::to_string(line_of(read_text(log), "v_zz")),
                      "no column 'v_z'"});
}

TEST_F(AnalyzeLammpsCliTest, ANonNumericValueNamesLineAndColumn) {
  const std::string log = log_with("0.59250535785998615", "0.5925053578599861x");
  expect_usage_error(run_cli({"analyze-lammps", log, "--config", kConfig}),
                     {log + ":" + std::to_string(line_of(read_text(log), "0.5925053578599861x")),
                      "column 'v_phi'", "not a number"});
}

TEST_F(AnalyzeLammpsCliTest, AConfigOfAnotherTimeStepIsRefused) {
  const std::string config = config_with({{"dt_tc", 0.01}});
  expect_usage_error(run_cli({"analyze-lammps", kLog, "--config", config}),
                     {kLog, "column 'Time'", "time step", config});
}

TEST_F(AnalyzeLammpsCliTest, AConfigThatIsNotStressControlledIsRefused) {
  const std::string config = config_with({{"protocol", {{"kind", "nve"}, {"pressure", nullptr},
                                                         {"stress_ratio", nullptr},
                                                         {"cell_dof", nullptr}}}});
  expect_usage_error(run_cli({"analyze-lammps", kLog, "--config", config}),
                     {config, "field 'protocol.kind'", "stress"});
}

TEST_F(AnalyzeLammpsCliTest, ABadConfigIsNamed) {
  const std::string config = config_with({{"outcome", {{"smothing_tc", 10}}}});
  expect_usage_error(run_cli({"analyze-lammps", kLog, "--config", config}),
                     {config, "field 'outcome.smothing_tc'"});
}

TEST_F(AnalyzeLammpsCliTest, AMissingLogIsNamed) {
  const std::string log = (dir_ / "none.log").string();
  expect_usage_error(run_cli({"analyze-lammps", log, "--config", kConfig}), {log, "cannot open"});
}

TEST_F(AnalyzeLammpsCliTest, WithoutConfigIsAUsageError) {
  expect_usage_error(run_cli({"analyze-lammps", kLog}), {"--config"});
}

TEST_F(AnalyzeLammpsCliTest, AnUnwritableOutIsOneLineAndLeavesNothing) {
  write_text(dir_ / "file", "not a directory\n");
  const std::string out = (dir_ / "file" / "verdict.json").string();
  expect_usage_error(run_cli({"analyze-lammps", kLog, "--config", kConfig, "--out", out}),
                     {"--out", out, "cannot write"});
  EXPECT_EQ(read_text(dir_ / "file"), "not a directory\n");
}

}  // namespace
}  // namespace flowarrest
