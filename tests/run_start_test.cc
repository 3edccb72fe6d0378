// Runs started from another run's final state ("start": {"kind": "run"}): S steps and S more
// from their end are the 2S steps of one run, bit for bit, under every protocol; the child
// records its parent's identity; a missing, unfinished, failed, changed or mismatched parent is
// refused on one line naming start.path.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "campaign/run_identity.h"
#include "engine/final_state.h"
#include "engine/run.h"
#include "engine/run_config.h"
#include "engine/simulation.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_text;
using testing::write_text;

struct ProtocolCase {
  std::string name;
  json protocol;
  double phi = 0.1;
};

void PrintTo(const ProtocolCase& c, std::ostream* os) { *os << c.name; }

const std::vector<ProtocolCase> kProtocols = {
    {"nve", {{"kind", "nve"}}, 0.3},
    {"shear_rate", {{"kind", "shear_rate"}, {"shear_rate", 0.05}}, 0.3},
    // Flowing, so that the judge never ends the run early at an arrest.
    {"stress", {{"kind", "stress"}, {"pressure", 1e-4}, {"stress_ratio", 0.5}}, 0.1},
};

json first_run(const ProtocolCase& c, long steps) {
  return {{"N", 200},
          {"seed", 7},
          {"start", {{"kind", "random"}, {"phi", c.phi}}},
          {"contact", {{"mu_s", 0.3}}},
          {"protocol", c.protocol},
          {"steps", steps},
          {"sample_every", 100}};
}

// The same run continued from the run in `parent` (a path relative to the config's directory).
json child_of(const ProtocolCase& c, const std::string& parent, long steps) {
  json j = first_run(c, steps);
  j.erase("N");
  j.erase("seed");
  j["start"] = {{"kind", "run"}, {"path", parent}};
  return j;
}

RunResult run_config(const fs::path& dir, const std::string& name, const json& config) {
  write_text(dir / (name + ".json"), config.dump());
  return run_to_directory(load_run_config((dir / (name + ".json")).string()), dir / name);
}

std::vector<std::string> last_row(const fs::path& run_dir) {
  std::istringstream series(read_text(run_dir / "timeseries.csv"));
  std::string line, last;
  while (std::getline(series, line)) last = line;
  std::vector<std::string> cells;
  std::istringstream row(last);
  for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
  return cells;
}

// Every column of a sample but the run's own counters: step, time, flips and neighbour builds.
std::vector<std::string> state_columns(const fs::path& run_dir) {
  std::vector<std::string> cells = last_row(run_dir);
  EXPECT_EQ(cells.size(), 42u);
  cells.erase(cells.end() - 2, cells.end());  // flips, neighbor_builds
  cells.erase(cells.begin(), cells.begin() + 2);  // step, time
  return cells;
}

SystemState final_system(const fs::path& run_dir) {
  return Simulation::saved_system(read_final_state(run_dir).simulation);
}

class ChainedRun : public ::testing::TestWithParam<ProtocolCase> {};

TEST_P(ChainedRun, ContinuesItsParentBitForBit) {
  const ProtocolCase& c = GetParam();
  const fs::path dir = testing::scratch_dir("run_start_chain_" + c.name);
  constexpr long kSteps = 1500;
  run_config(dir, "whole", first_run(c, 2 * kSteps));
  run_config(dir, "parent", first_run(c, kSteps));
  const RunResult child = run_config(dir, "child", child_of(c, "parent", kSteps));
  EXPECT_EQ(child.steps, kSteps);

  const SystemState whole = final_system(dir / "whole"), chained = final_system(dir / "child");
  const Particles &a = whole.particles, &b = chained.particles;
  EXPECT_EQ(a.id, b.id);
  for (const auto& [column_a, column_b] :
       {std::pair{&a.x, &b.x}, {&a.y, &b.y}, {&a.z, &b.z}, {&a.vx, &b.vx}, {&a.vy, &b.vy}, {&a.vz, &b.vz},
        {&a.wx, &b.wx}, {&a.wy, &b.wy}, {&a.wz, &b.wz}, {&a.fx, &b.fx}, {&a.tz, &b.tz}}) {
    EXPECT_TRUE(*column_a == *column_b) << c.name << ": a particle column differs";
  }
  EXPECT_TRUE(whole.box.h() == chained.box.h()) << c.name;
  // The observables too, the cell's rate (the strain-rate columns) among them.
  EXPECT_EQ(state_columns(dir / "whole"), state_columns(dir / "child")) << c.name;

  // The child's clock starts afresh: its first sample is its parent's last state at t = 0.
  const auto child_row = last_row(dir / "child");
  EXPECT_EQ(child_row.front(), std::to_string(kSteps));
  const json summary = json::parse(read_text(dir / "child" / "summary.json"));
  EXPECT_EQ(summary["steps"], kSteps);
  const json whole_summary = json::parse(read_text(dir / "whole" / "summary.json"));
  const json parent_summary = json::parse(read_text(dir / "parent" / "summary.json"));
  if (c.name != "nve") {
    // Strain is the run's own: the parent's and the child's add up to the whole run's.
    EXPECT_NEAR(parent_summary["total_strain"].get<double>() + summary["total_strain"].get<double>(),
                whole_summary["total_strain"].get<double>(), 1e-9 * whole_summary["total_strain"].get<double>());
    EXPECT_LT(summary["total_strain"].get<double>(), whole_summary["total_strain"].get<double>());
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Protocols, ChainedRun, ::testing::ValuesIn(kProtocols),
                         [](const auto& info) { return info.param.name; });

// The child's resolved config names its parent by the final state's checksum, and so does its
// identity: children of different parents never share one, and a grandchild's differs from
// its parent's. Where the parent lies is no part of it.
TEST(RunStart, ChildIdentityIsItsParents) {
  const ProtocolCase& c = kProtocols.back();
  const fs::path dir = testing::scratch_dir("run_start_identity");
  run_config(dir, "parent_a", first_run(c, 400));
  json other = first_run(c, 400);
  other["seed"] = 8;
  run_config(dir, "parent_b", other);
  run_config(dir, "child_a", child_of(c, "parent_a", 400));
  const json resolved = json::parse(read_text(dir / "child_a" / "config.json"));
  EXPECT_EQ(resolved["start"]["kind"], "run");
  EXPECT_EQ(resolved["start"]["parent"], read_final_state(dir / "parent_a").checksum);
  EXPECT_EQ(resolved["start"]["parent"].get<std::string>().size(), 16u);

  const auto hash_of = [&](const json& spec) { return run_hash(spec, (dir / "x.json").string()); };
  const std::string a = hash_of(child_of(c, "parent_a", 400)), b = hash_of(child_of(c, "parent_b", 400));
  EXPECT_NE(a, b);
  EXPECT_EQ(a, hash_of(resolved));  // the resolved config is the same run
  run_config(dir, "grandchild", child_of(c, "child_a", 400));
  const json grandchild = json::parse(read_text(dir / "grandchild" / "config.json"));
  EXPECT_EQ(grandchild["start"]["parent"], read_final_state(dir / "child_a").checksum);
  EXPECT_NE(grandchild["start"]["parent"], resolved["start"]["parent"]);

  fs::rename(dir / "parent_a", dir / "moved");
  EXPECT_EQ(hash_of(child_of(c, "moved", 400)), a);
  fs::remove_all(dir);
}

// A resumed child is still its parent's: the checkpoint's config names the parent's state.
TEST(RunStart, ResolvedChildConfigIsRefusedOnceItsParentChanged) {
  const ProtocolCase& c = kProtocols.back();
  const fs::path dir = testing::scratch_dir("run_start_changed");
  run_config(dir, "parent", first_run(c, 400));
  run_config(dir, "child", child_of(c, "parent", 400));
  fs::remove_all(dir / "parent");
  json other = first_run(c, 400);
  other["seed"] = 9;
  run_config(dir, "parent", other);
  try {
    load_run_config((dir / "child" / "config.json").string());
    ADD_FAILURE() << "a child config whose parent changed was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "start.parent");
    EXPECT_NE(e.message().find("the parent has changed"), std::string::npos) << e.message();
  }
  fs::remove_all(dir);
}

class RunStartCli : public testing::CliScratchTest {
 protected:
  RunStartCli() : CliScratchTest("run_start_cli") {}
};

// Each bad parent: exit 2, one line naming the config, start.path (or the field at fault) and
// why, and nothing written.
TEST_F(RunStartCli, BadParentsAreRefusedOnOneLine) {
  const ProtocolCase& c = kProtocols.back();
  run_config(dir_, "parent", first_run(c, 400));
  // A run whose dynamics failed: twelve spheres compress into a cell thinner than twice the
  // interaction range.
  json failing = first_run(c, 0);
  failing["N"] = 12;
  failing["duration_tc"] = 2000;
  failing.erase("steps");
  run_config(dir_, "failed", failing);
  const bool failed_run_failed = json::parse(read_text(dir_ / "failed" / "summary.json"))["status"] == "failed";
  fs::create_directories(dir_ / "unfinished.partial");
  fs::create_directories(dir_ / "not_a_run");
  fs::create_directories(dir_ / "corrupt");
  write_text(dir_ / "corrupt" / "summary.json", "{}");
  write_text(dir_ / "corrupt" / kFinalStateFileName, "FLOWARCK but not a state");

  json mismatched = child_of(c, "parent", 400);
  mismatched["contact"]["mu_s"] = 0.1;
  json with_n = child_of(c, "parent", 400);
  with_n["N"] = 200;
  json no_path = child_of(c, "parent", 400);
  no_path["start"].erase("path");
  json wrong_parent = child_of(c, "parent", 400);
  wrong_parent["start"]["parent"] = "0123456789abcdef";
  std::vector<std::pair<json, std::vector<std::string>>> cases = {
      {child_of(c, "missing", 400), {"'start.path'", "missing: no such run directory"}},
      {child_of(c, "unfinished", 400), {"'start.path'", "the run has not finished", "resume it first"}},
      {child_of(c, "not_a_run", 400), {"'start.path'", "no summary.json"}},
      {child_of(c, "corrupt", 400), {"'start.path'", "refusing the checkpoint"}},
      {mismatched, {"'start.path'", "contact.mu_s: 0.3 in the parent run, 0.1 here"}},
      {with_n, {"'N'", "must be omitted with start.kind \"run\""}},
      {no_path, {"'start.path'", "is required with start.kind \"run\""}},
      {wrong_parent, {"'start.parent'", "the parent has changed"}},
  };
  if (failed_run_failed) {
    cases.push_back({child_of(c, "failed", 400), {"'start.path'", "the run failed", "leaves no final state"}});
  } else {
    ADD_FAILURE() << "the failing run did not fail: the failed-parent case is untested";
  }
  for (const auto& [config, fragments] : cases) {
    const fs::path path = write_config("bad.json", config.dump());
    const auto r = run_cli({"run", path.string(), "--out", (dir_ / "out").string()});
    testing::expect_usage_error(r, {path.string()});
    for (const auto& fragment : fragments) {
      EXPECT_NE(r.err.find(fragment), std::string::npos) << "'" << fragment << "' missing from: " << r.err;
    }
    EXPECT_FALSE(fs::exists(dir_ / "out"));
    EXPECT_FALSE(fs::exists(dir_ / "out.partial"));
  }
}

// A child from the command line, and `start` writing its parent's final state as a data file.
TEST_F(RunStartCli, RunAndStartTakeAParent) {
  const ProtocolCase& c = kProtocols.back();
  run_config(dir_, "parent", first_run(c, 400));
  const fs::path child = write_config("child.json", child_of(c, "parent", 400).dump());
  const auto r = run_cli({"run", child.string(), "--out", (dir_ / "child").string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "child" / kFinalStateFileName));
  const auto start = run_cli({"start", child.string(), "--out", (dir_ / "start.data").string()});
  ASSERT_EQ(start.status, 0) << start.err;
  EXPECT_NE(start.out.find("the final state of the run in"), std::string::npos) << start.out;
}

}  // namespace
}  // namespace flowarrest
