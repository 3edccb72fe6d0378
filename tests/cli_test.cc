// The `flowarrest` program as a user meets it: exit statuses, one-line errors, and the files a
// run leaves behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/lammps_dump.h"
#include "engine/run_config.h"
#include "engine/version.h"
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

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::size_t count_of(const std::string& text, const std::string& fragment) {
  std::size_t count = 0;
  for (auto at = text.find(fragment); at != std::string::npos; at = text.find(fragment, at + 1)) {
    ++count;
  }
  return count;
}

fs::path partial_of(const fs::path& dir) {
  fs::path partial = dir;
  partial += ".partial";
  return partial;
}

// A small sheared run that finishes in well under a second.
const json kSmallRun = {{"N", 50},
                        {"start", {{"kind", "random"}, {"phi", 0.1}}},
                        {"protocol", {{"kind", "shear_rate"}, {"shear_rate", 0.01}}},
                        {"steps", 200},
                        {"sample_every", 50},
                        {"dump_every", 100}};

// Each test gets its own scratch directory, which also holds the captured stdout and stderr.
class CliTest : public testing::CliScratchTest {
 protected:
  CliTest() : CliScratchTest("cli") {}
};

void expect_no_output_directory(const fs::path& dir) {
  EXPECT_FALSE(fs::exists(dir)) << dir;
  EXPECT_FALSE(fs::exists(partial_of(dir))) << partial_of(dir);
}

void expect_completed_run(const CliResult& r, const fs::path& dir) {
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(partial_of(dir)));
  ASSERT_TRUE(fs::exists(dir / "summary.json")) << r.err;
  EXPECT_EQ(json::parse(read_text(dir / "summary.json")).at("status"), "completed");
}

TEST_F(CliTest, HelpMentionsTheRunSubcommand) {
  const CliResult r = run_cli({"--help"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("run"), std::string::npos) << r.out;
}

TEST_F(CliTest, RunHelpListsEveryOption) {
  const CliResult r = run_cli({"run", "--help"});
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* option : {"--out", "--force", "--quiet", "--print-config", "CONFIG"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option << " missing from:\n" << r.out;
  }
}

// One short line a subcommand, as git and cargo list theirs: the details are in each
// subcommand's own --help.
TEST_F(CliTest, HelpListsEachSubcommandOnOneShortLine) {
  for (const char* parent : {"", "campaign", "report"}) {
    const CliResult r = *parent ? run_cli({parent, "--help"}) : run_cli({"--help"});
    const std::string args = *parent ? parent : "flowarrest";
    ASSERT_EQ(r.status, 0) << r.err;
    std::istringstream lines(r.out);
    int listed = 0;
    bool in_list = false;
    for (std::string line; std::getline(lines, line);) {
      EXPECT_LE(line.size(), 100u) << args << " --help: " << line;
      if (line.rfind("Subcommands:", 0) == 0) in_list = true;
      else if (in_list && line.rfind("  ", 0) == 0) ++listed;
      else in_list = false;
    }
    EXPECT_GE(listed, 2) << r.out;
  }
  const CliResult details = run_cli({"analyze-lammps", "--help"});
  EXPECT_NE(details.out.find("c_vir[1]"), std::string::npos) << "the details stay in the subcommand's help";
}

TEST_F(CliTest, VersionPrintsTheEngineVersionBuildTypeAndSimdLevels) {
  const CliResult r = run_cli({"--version"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind(std::string("flowarrest ") + kEngineVersion + "\n", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("build type: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("SIMD levels compiled in: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("running here: "), std::string::npos) << r.out;
}

TEST_F(CliTest, NoSubcommandIsAUsageError) { expect_usage_error(run_cli({})); }

TEST_F(CliTest, UnknownSubcommandIsAUsageError) {
  expect_usage_error(run_cli({"simulate"}), {"simulate"});
}

TEST_F(CliTest, UnknownTopLevelOptionIsAUsageError) {
  expect_usage_error(run_cli({"--bogus"}), {"--bogus"});
}

TEST_F(CliTest, UnknownOptionIsAUsageError) {
  expect_usage_error(run_cli({"run", "--bogus"}), {"--bogus"});
}

TEST_F(CliTest, RunWithoutOutIsAUsageError) {
  expect_usage_error(run_cli({"run", "--quiet"}), {"--out"});
}

TEST_F(CliTest, PrintConfigWithoutConfigPrintsTheResolvedDemo) {
  const CliResult r = run_cli({"run", "--print-config"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json demo = to_json(load_run_config(testing::source_path("configs/demo.json")));
  EXPECT_EQ(json::parse(r.out), demo);
}

TEST_F(CliTest, PrintConfigOfAFileFillsInDefaults) {
  const fs::path config = write_config("small.json", kSmallRun.dump());
  const CliResult r = run_cli({"run", config.string(), "--print-config"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out), to_json(parse_run_config(kSmallRun.dump(), config.string())));
}

TEST_F(CliTest, SmallRunWritesEveryOutput) {
  const fs::path config = write_config("small.json", kSmallRun.dump());
  const fs::path out = dir_ / "run";
  const CliResult r = run_cli({"run", config.string(), "--out", out.string(), "--quiet"});
  expect_completed_run(r, out);
  EXPECT_EQ(r.err, "");

  const RunConfig written = load_run_config((out / "config.json").string());
  EXPECT_EQ(to_json(written), to_json(parse_run_config(kSmallRun.dump(), config.string())));
  EXPECT_EQ(json::parse(read_text(out / "config.json")).at("engine_version"), kEngineVersion);

  const json summary = json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("steps"), 200);
  EXPECT_EQ(summary.at("N"), 50);
  EXPECT_EQ(summary.at("final").at("step"), 200);

  const std::vector<std::string> rows = lines_of(read_text(out / "timeseries.csv"));
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0].rfind("step,time,", 0), 0u) << rows[0];
  for (std::size_t k = 1; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].substr(0, rows[k].find(',')), std::to_string(50 * (k - 1))) << rows[k];
  }

  const fs::path dump = out / "dump.lammpstrj";
  EXPECT_EQ(count_of(read_text(dump), "ITEM: BOX BOUNDS xy xz yz pp pp pp\n"), 3u);
  const std::vector<DumpSnapshot> snapshots = read_lammps_dump(dump.string());
  ASSERT_EQ(snapshots.size(), 3u);
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    EXPECT_EQ(snapshots[k].timestep, static_cast<long>(100 * k));
    EXPECT_EQ(snapshots[k].rows.size(), 50u);
  }
}

TEST_F(CliTest, ExistingOutputDirectoryIsLeftUntouched) {
  const fs::path config = write_config("small.json", kSmallRun.dump());
  const fs::path out = dir_ / "run";
  fs::create_directories(out);
  write_text(out / "keep.txt", "earlier results\n");

  expect_usage_error(run_cli({"run", config.string(), "--out", out.string(), "--quiet"}),
                     {out.string(), "already exists", "--force"});
  EXPECT_EQ(read_text(out / "keep.txt"), "earlier results\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1);
  EXPECT_FALSE(fs::exists(partial_of(out)));
}

TEST_F(CliTest, ForceReplacesAnExistingOutputDirectory) {
  const fs::path config = write_config("small.json", kSmallRun.dump());
  const fs::path out = dir_ / "run";
  fs::create_directories(out);
  write_text(out / "keep.txt", "earlier results\n");

  const CliResult r =
      run_cli({"run", config.string(), "--out", out.string(), "--force", "--quiet"});
  expect_completed_run(r, out);
  EXPECT_FALSE(fs::exists(out / "keep.txt"));
  EXPECT_TRUE(fs::exists(out / "config.json"));
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
}

// A bad input: the config text, an optional data file it points to, and what the one error
// line must mention besides the config file's name.
// Six columns where atom_style sphere needs 7 or 10, on line 11.
constexpr const char* kMalformedDataFile =
    "LAMMPS data file\n"
    "\n"
    "2 atoms\n"
    "1 atom types\n"
    "0 5 xlo xhi\n0 5 ylo yhi\n0 5 zlo zhi\n"
    "\nAtoms # sphere\n\n"
    "1 1 1.0 1.9 1.0 1.0\n"
    "2 1 1.0 1.9 3.0 3.0 3.0\n";

// Two atoms at the same position: the initial forces are NaN.
constexpr const char* kCoincidentAtomsDataFile =
    "LAMMPS data file\n"
    "\n"
    "2 atoms\n"
    "1 atom types\n"
    "0 5 xlo xhi\n0 5 ylo yhi\n0 5 zlo zhi\n"
    "\nAtoms # sphere\n\n"
    "1 1 1.0 1.9 1.0 1.0 1.0\n"
    "2 1 1.0 1.9 1.0 1.0 1.0\n";

const testing::BadConfig kBadInputs[] = {
    {"MalformedJson", "{\n  \"N\": 50,\n", "", {"malformed JSON"}},
    {"UnknownField", R"({"N": 50, "sample_evry": 10})", "", {"field 'sample_evry'"}},
    {"NegativeMuS", R"({"N": 50, "contact": {"mu_s": -0.3}})", "", {"field 'contact.mu_s'"}},
    {"UnplaceablePhi", R"({"N": 2000, "start": {"kind": "random", "phi": 0.5}})", "",
     {"field 'start.phi'", "too dense"}},
    {"MissingDataFile", R"({"start": {"kind": "data_file", "path": "missing.data"}})", "",
     {"field 'start.path'", "missing.data", "cannot open"}},
    {"MalformedDataFile", R"({"start": {"kind": "data_file", "path": "bad.data"}})",
     kMalformedDataFile, {"field 'start.path'", "bad.data:11: Atoms: expected 7 or 10 columns"}},
    {"CoincidentAtoms", R"({"start": {"kind": "data_file", "path": "bad.data"}})",
     kCoincidentAtomsDataFile, {"field 'start.path'", "bad.data", "atom 1", "coincides"}},
};

class CliBadInputTest : public CliTest, public ::testing::WithParamInterface<testing::BadConfig> {};

TEST_P(CliBadInputTest, ExitsTwoWithOneLineAndNoOutput) {
  const fs::path out = dir_ / "run";
  expect_refused(GetParam(), "run", out);
  expect_no_output_directory(out);
}

INSTANTIATE_TEST_SUITE_P(CliBadInputs, CliBadInputTest, ::testing::ValuesIn(kBadInputs), testing::bad_config_name);

TEST_F(CliTest, MissingConfigFileIsNamed) {
  const fs::path missing = dir_ / "none.json";
  expect_usage_error(run_cli({"run", missing.string(), "--out", (dir_ / "run").string()}),
                     {missing.string()});
  expect_no_output_directory(dir_ / "run");
}

// An output directory that cannot be created (its parent is a file) is one line, status 2.
TEST_F(CliTest, UncreatableOutputDirectoryIsOneLine) {
  const fs::path config = write_config("run.json", kSmallRun.dump());
  write_text(dir_ / "file", "not a directory\n");
  expect_usage_error(run_cli({"run", config.string(), "--out", (dir_ / "file" / "run").string()}),
                     {"file"});
}

// --resume over an existing result is refused rather than replacing it.
TEST_F(CliTest, ResumeOverAnExistingDirectoryIsRefused) {
  const fs::path out = dir_ / "run";
  // A run interrupted at once: SIGTERM from inside the shell before it starts stepping.
  json slow = kSmallRun;
  slow["steps"] = 2000000;
  slow["N"] = 300;
  write_config("slow.json", slow.dump());
  const std::string series = testing::shell_quote((partial_of(out) / "timeseries.csv").string());
  const CliResult interrupted = testing::run_shell(
      testing::flowarrest_command({"run", (dir_ / "slow.json").string(), "--out", out.string(), "--quiet"}) +
          " & pid=$!; for i in $(seq 1 2000); do [ $(cat " + series +
          " 2>/dev/null | wc -l) -gt 2 ] && break; sleep 0.005; done; kill -TERM $pid; wait $pid",
      dir_);
  ASSERT_EQ(interrupted.status, 3) << interrupted.err;
  fs::create_directories(out);
  expect_usage_error(run_cli({"run", "--resume", out.string(), "--quiet"}), {out.string(), "exists"});
  EXPECT_TRUE(fs::exists(partial_of(out) / "checkpoint.bin"));
}

// A stop requested by SIGTERM whose checkpoint cannot be written fails the run (status 1, one
// line), after the run has started.
TEST_F(CliTest, UnwritableCheckpointOnSigtermFailsTheRun) {
  json slow = kSmallRun;
  slow["steps"] = 2000000;
  slow["N"] = 300;
  const fs::path config = write_config("slow.json", slow.dump());
  const fs::path out = dir_ / "run";
  const std::string partial = testing::shell_quote(partial_of(out).string());
  const std::string series = testing::shell_quote((partial_of(out) / "timeseries.csv").string());
  const CliResult r = testing::run_shell(
      testing::flowarrest_command({"run", config.string(), "--out", out.string(), "--quiet"}) +
          " & pid=$!; for i in $(seq 1 2000); do [ $(cat " + series +
          " 2>/dev/null | wc -l) -gt 2 ] && break; sleep 0.005; done; mkdir -p " + partial +
          "/checkpoint.bin.tmp/x; kill -TERM $pid; wait $pid",
      dir_);
  EXPECT_EQ(r.status, 1) << r.err;
  const std::vector<std::string> lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("error: run failed: ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("checkpoint.bin.tmp"), std::string::npos) << lines[0];
  expect_no_output_directory(out);
}

}  // namespace
}  // namespace flowarrest
