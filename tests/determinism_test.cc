// The same config and seed give bit-identical outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "engine/run.h"
#include "engine/run_config.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RunConfig sheared_gas(int seed) {
  return parse_run_config(R"({"N": 300, "seed": )" + std::to_string(seed) + R"(,
    "start": {"kind": "random", "phi": 0.3},
    "protocol": {"kind": "shear_rate", "shear_rate": 0.05},
    "steps": 1500, "sample_every": 50, "dump_every": 500})",
                          "determinism.json");
}

TEST(Determinism, SameConfigAndSeedGiveIdenticalFiles) {
  const auto dir = testing::scratch_dir("determinism");
  run_to_directory(sheared_gas(3), dir / "a");
  run_to_directory(sheared_gas(3), dir / "b");
  run_to_directory(sheared_gas(4), dir / "c");
  for (const char* file : {"timeseries.csv", "dump.lammpstrj", "config.json"}) {
    const std::string a = slurp(dir / "a" / file);
    ASSERT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, slurp(dir / "b" / file)) << file;
  }
  EXPECT_NE(slurp(dir / "a" / "timeseries.csv"), slurp(dir / "c" / "timeseries.csv"));
  // Every row has as many fields as the header names.
  std::istringstream rows(slurp(dir / "a" / "timeseries.csv"));
  std::string header, row;
  std::getline(rows, header);
  const auto fields = std::count(header.begin(), header.end(), ',');
  while (std::getline(rows, row)) ASSERT_EQ(std::count(row.begin(), row.end(), ','), fields) << row;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace flowarrest
