// bench/'s flowarrest_size_scaling: one table row per config with the steps it timed, and its
// bad input refused in one line with status 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/cli_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::expect_usage_error;

std::string shear_config(int n) {
  const nlohmann::json j = {{"N", n},
                            {"seed", 3},
                            {"start", {{"kind", "random"}, {"phi", 0.3}}},
                            {"protocol", {{"kind", "shear_rate"}, {"shear_rate", 1e-3}}},
                            {"steps", 1000}};
  return j.dump();
}

class SizeScalingCliTest : public testing::CliScratchTest {
 protected:
  SizeScalingCliTest() : CliScratchTest("size_scaling") {}
  CliResult run_tool(std::initializer_list<std::string> args) const {
    std::string command = testing::shell_quote(FLOWARREST_SIZE_SCALING_BINARY);
    for (const std::string& word : args) command.append(" ").append(testing::shell_quote(word));
    return testing::run_shell(command, dir_);
  }
};

TEST_F(SizeScalingCliTest, TimesEveryConfigInBlocksOfTheGivenParticleSteps) {
  const fs::path small = write_config("small.json", shear_config(200));
  const fs::path large = write_config("large.json", shear_config(400));
  const CliResult r =
      run_tool({small.string(), large.string(), "--particle-steps", "20000", "--rounds", "3", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // 20000 particle-steps a block: 100 steps of N = 200 and 50 of N = 400, three rounds each.
  EXPECT_NE(r.out.find("| " + small.string() + " | 200 | 300 | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| " + large.string() + " | 400 | 150 | "), std::string::npos) << r.out;
  // The first config is the reference of the relative columns.
  const auto first_row = r.out.find("| " + small.string());
  EXPECT_NE(r.out.find("| +0.0% | +0.0% |", first_row), std::string::npos) << r.out;
}

TEST_F(SizeScalingCliTest, RunsAConfigsStartRepeatedAlongItsLatticeVectors) {
  const fs::path config = write_config("base.json", shear_config(200));
  const std::string stacked = config.string() + "@1x2x3";
  const CliResult r = run_tool({config.string(), stacked, "--particle-steps", "24000", "--rounds", "1", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  // Six copies of N = 200: 20 steps a block of 24000 particle-steps, against 120 for one.
  EXPECT_NE(r.out.find("| " + config.string() + " | 200 | 120 | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| " + stacked + " | 1200 | 20 | "), std::string::npos) << r.out;
}

TEST_F(SizeScalingCliTest, ShowsProgressUnlessQuiet) {
  const fs::path config = write_config("one.json", shear_config(200));
  const CliResult r = run_tool({config.string(), "--particle-steps", "2000", "--rounds", "2"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("round 2/2 done"), std::string::npos) << r.err;
}

TEST_F(SizeScalingCliTest, RefusesBadInputInOneLine) {
  const fs::path good = write_config("good.json", shear_config(200));
  expect_usage_error(run_tool({}), {"CONFIG"});
  expect_usage_error(run_tool({(dir_ / "missing.json").string()}), {"missing.json"});
  expect_usage_error(run_tool({good.string(), "--rounds", "0"}), {"--rounds"});
  expect_usage_error(run_tool({good.string(), "--particle-steps", "-5"}), {"--particle-steps"});
  expect_usage_error(run_tool({good.string() + "@1x0x2"}), {"good.json@1x0x2", "copies"});
  expect_usage_error(run_tool({good.string() + "@1000x1000x2"}), {"good.json@1000x1000x2", "copies"});
  expect_usage_error(run_tool({(dir_ / "missing.json").string() + "@2x2x2"}), {"missing.json"});
  const fs::path bad_field = write_config("bad_field.json", R"({"N": 200, "skin": -1})");
  expect_usage_error(run_tool({bad_field.string()}), {"bad_field.json", "skin"});
  const fs::path no_data = write_config(
      "no_data.json", R"({"start": {"kind": "data_file", "path": "absent.data"}, "steps": 10})");
  expect_usage_error(run_tool({good.string(), no_data.string()}), {"no_data.json", "start.path", "absent.data"});
}

}  // namespace
}  // namespace flowarrest
