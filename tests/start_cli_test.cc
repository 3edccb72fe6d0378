// `flowarrest start`: the start a run config describes, as a LAMMPS data file from which
// `flowarrest run` gives the random start's run to the last bit; and its bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/lammps_data.h"
#include "engine/run.h"
#include "engine/run_config.h"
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

// A short stress-controlled run: the outcome detector and the steady means take part, and a
// dump every 500 steps compares positions too.
json stress_run(const json& start) {
  json j = {{"start", start},
            {"contact", {{"mu_s", 0.3}, {"contact_velocity", "peculiar"}}},
            {"protocol", {{"kind", "stress"}, {"pressure", 1e-4}, {"stress_ratio", 0.3}}},
            {"steps", 3000},
            {"sample_every", 100},
            {"dump_every", 500}};
  return j;
}

json random_run() {
  json j = stress_run({{"kind", "random"}, {"phi", 0.1}});
  j["N"] = 200;
  j["seed"] = 7;
  return j;
}

class StartCliTest : public testing::CliScratchTest {
 protected:
  StartCliTest() : CliScratchTest("start_cli") {}
};

TEST_F(StartCliTest, HelpListsEveryOption) {
  const CliResult r = run_cli({"start", "--help"});
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* option : {"CONFIG", "--out", "data_file"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option << " missing from:\n" << r.out;
  }
}

TEST_F(StartCliTest, WritesTheStateTheRunStartsFrom) {
  const fs::path config = write_config("random.json", random_run().dump());
  const fs::path data = dir_ / "start.data";
  const CliResult r = run_cli({"start", config.string(), "--out", data.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("200 atoms"), std::string::npos) << r.out;

  const SystemState expected = initial_state(load_run_config(config.string()));
  const SystemState written = read_lammps_data(data.string());
  EXPECT_EQ(written.box, expected.box);
  const Particles &p = written.particles, &q = expected.particles;
  EXPECT_EQ(p.id, q.id);
  EXPECT_EQ(p.radius, q.radius);
  EXPECT_EQ(p.mass, q.mass);
  EXPECT_EQ(p.x, q.x);
  EXPECT_EQ(p.y, q.y);
  EXPECT_EQ(p.z, q.z);
  EXPECT_EQ(p.vx, q.vx);
  EXPECT_EQ(p.wz, q.wz);
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"cli.stderr", "cli.stdout", "random.json", "start.data"}))
      << "no temporary file is left behind";
}

// The file-started run and the random-started run are one run: the same time series and
// dumps byte for byte, and the same summary but for the wall-clock figures.
TEST_F(StartCliTest, RunFromTheFileIsTheRandomStartsRunBitForBit) {
  const fs::path random = write_config("random.json", random_run().dump());
  ASSERT_EQ(run_cli({"start", random.string(), "--out", (dir_ / "start.data").string()}).status, 0);
  const fs::path from_file =
      write_config("from_file.json", stress_run({{"kind", "data_file"}, {"path", "start.data"}}).dump());

  const CliResult a = run_cli({"run", random.string(), "--out", (dir_ / "a").string(), "--quiet"});
  const CliResult b = run_cli({"run", from_file.string(), "--out", (dir_ / "b").string(), "--quiet"});
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  for (const char* file : {"timeseries.csv", "dump.lammpstrj"}) {
    const std::string series = read_text(dir_ / "a" / file);
    ASSERT_GT(series.size(), 1000u) << file;
    EXPECT_TRUE(series == read_text(dir_ / "b" / file)) << file << " differs";
  }
  json sa = json::parse(read_text(dir_ / "a" / "summary.json"));
  json sb = json::parse(read_text(dir_ / "b" / "summary.json"));
  for (json* s : {&sa, &sb}) {
    s->erase("wall_seconds");
    s->erase("particle_steps_per_second");
  }
  EXPECT_EQ(sa.at("steps"), 3000);
  EXPECT_TRUE(sa.contains("steady_state"));
  EXPECT_EQ(sa, sb);
}

// A data-file start is written back as it was read: start is idempotent.
TEST_F(StartCliTest, ADataFileStartIsWrittenBackUnchanged) {
  const fs::path random = write_config("random.json", random_run().dump());
  ASSERT_EQ(run_cli({"start", random.string(), "--out", (dir_ / "first.data").string()}).status, 0);
  const fs::path from_file =
      write_config("from_file.json", stress_run({{"kind", "data_file"}, {"path", "first.data"}}).dump());
  const CliResult r = run_cli({"start", from_file.string(), "--out", (dir_ / "second.data").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(dir_ / "second.data"), read_text(dir_ / "first.data"));
}

TEST_F(StartCliTest, WithoutConfigWritesTheDemoStart) {
  const fs::path data = dir_ / "demo.data";
  ASSERT_EQ(run_cli({"start", "--out", data.string()}).status, 0);
  const RunConfig demo = load_run_config(testing::source_path("configs/demo.json"));
  EXPECT_EQ(read_lammps_data(data.string()).particles.size(),
            std::get<RandomStartSpec>(demo.start).n);
}

TEST_F(StartCliTest, WithoutOutIsAUsageError) {
  expect_usage_error(run_cli({"start"}), {"--out"});
}

TEST_F(StartCliTest, AnUnwritableOutIsOneLineAndLeavesNothing) {
  const fs::path config = write_config("random.json", random_run().dump());
  write_text(dir_ / "file", "not a directory\n");
  const fs::path out = dir_ / "file" / "start.data";
  expect_usage_error(run_cli({"start", config.string(), "--out", out.string()}),
                     {"--out", out.string(), "cannot write"});
  EXPECT_EQ(read_text(dir_ / "file"), "not a directory\n");
  // Nothing but the config, the file and the captured output.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"cli.stderr", "cli.stdout", "file", "random.json"}));
}

const testing::BadConfig kBadStarts[] = {
    {"MalformedJson", "{\n  \"N\": 50,\n", "", {"malformed JSON"}},
    {"UnknownField", R"({"N": 50, "sede": 3})", "", {"field 'sede'"}},
    {"UnplaceablePhi", R"({"N": 2000, "start": {"kind": "random", "phi": 0.5}})", "",
     {"field 'start.phi'", "too dense"}},
    {"MissingDataFile", R"({"start": {"kind": "data_file", "path": "missing.data"}})", "",
     {"field 'start.path'", "missing.data", "cannot open"}},
    {"CoincidentAtoms", R"({"start": {"kind": "data_file", "path": "bad.data"}})",
     "LAMMPS data file\n\n2 atoms\n1 atom types\n0 5 xlo xhi\n0 5 ylo yhi\n0 5 zlo zhi\n"
     "\nAtoms # sphere\n\n1 1 1.0 1.9 1.0 1.0 1.0\n2 1 1.0 1.9 1.0 1.0 1.0\n",
     {"field 'start.path'", "bad.data", "atom 1", "coincides"}},
    {"CellTooSmall", R"({"N": 2, "start": {"kind": "random", "phi": 0.1}})", "",
     {"initial state"}},
};

class BadStartTest : public StartCliTest, public ::testing::WithParamInterface<testing::BadConfig> {};

TEST_P(BadStartTest, ExitsTwoWithOneLineNamingConfigAndField) {
  const fs::path out = dir_ / "start.data";
  expect_refused(GetParam(), "start", out);
  EXPECT_FALSE(fs::exists(out));
}

INSTANTIATE_TEST_SUITE_P(StartBadInputs, BadStartTest, ::testing::ValuesIn(kBadStarts), testing::bad_config_name);

}  // namespace
}  // namespace flowarrest
