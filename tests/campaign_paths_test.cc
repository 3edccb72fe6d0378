// Campaigns of protocol paths (config.parents): each run starts from the final state of a done
// run of another campaign, the database records the parent, query follows the path both ways,
// and a campaign whose parents are missing or whose base sets a start is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "db/store.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

class CampaignPaths : public testing::CliScratchTest {
 protected:
  CampaignPaths() : CliScratchTest("campaign_paths") {}

  std::string db() const { return (dir_ / "paths.sqlite").string(); }
  // The database named relative to the scratch directory, as a user would from its own.
  testing::CliResult run_here(const std::string& args) const {
    return testing::run_shell("cd " + testing::shell_quote(dir_.string()) + " && " +
                                  testing::shell_quote(FLOWARREST_BINARY) + " " + args,
                              dir_);
  }

  testing::CliResult launch(const std::string& name, const json& config) const {
    const fs::path path = write_config(name + ".json", config.dump());
    return run_cli({"campaign", "launch", path.string(), "--db", db()});
  }
  db::Store::Table sql(const std::string& query, const std::vector<std::string>& params = {}) const {
    return db::Store::open(db(), db::Store::Mode::kReadOnly).query(query, params);
  }
};

// At mu_s = 0.3 a packing held at tau_a/p_a = 0.1 arrests, and at 0.8 it flows.
json preparation() {
  return {{"name", "prep"},
          {"base", {{"start", {{"kind", "random"}, {"phi", 0.1}}}, {"sample_every", 200}}},
          {"sweep", {{"mu_s", {0.3}}, {"stress_ratio", {0.1, 0.8}}, {"pressure", {1e-4}}, {"N", {120}}, {"seeds", 2}}},
          {"duration_tc", 3000},  // long enough for the packings at 0.1 to arrest (after 900 to 1300 t_c)
          {"refinement", {{"max_points", 0}}},
          {"executor", {{"workers", 2}}}};
}

// The arrested packings loaded from rest at two stress ratios.
json start_up() {
  return {{"name", "start-up"},
          {"base", {{"sample_every", 200}}},
          {"parents", {{"campaign", "prep"}, {"stress_ratio", 0.1}, {"outcome", "arrest"}}},
          {"sweep", {{"mu_s", {0.3}}, {"stress_ratio", {0.3, 0.8}}, {"pressure", {1e-4}}, {"N", {120}}, {"seeds", 2}}},
          {"duration_tc", 400},
          {"refinement", {{"max_points", 0}}},
          {"executor", {{"workers", 2}}}};
}

TEST_F(CampaignPaths, ChildrenStartFromTheirParentsAndThePathIsRecorded) {
  ASSERT_EQ(launch("prep", preparation()).status, 0);
  const auto arrested = sql(
      "SELECT r.hash, r.seed FROM runs r JOIN results res ON res.run_id = r.id JOIN campaign_runs cr ON cr.run_id = r.id"
      " JOIN campaigns c ON c.id = cr.campaign_id WHERE c.name = 'prep' AND r.stress_ratio = 0.1 AND res.outcome = 'arrest'"
      " ORDER BY r.seed");
  ASSERT_FALSE(arrested.rows.empty()) << "no parent arrested: the test has nothing to load";

  write_config("start-up.json", start_up().dump());
  const auto r = run_here("campaign launch start-up.json --db paths.sqlite --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto children = sql(
      "SELECT r.hash, r.spec_json, r.seed, r.status, parent.hash FROM runs r JOIN campaign_runs cr ON cr.run_id = r.id"
      " JOIN campaigns c ON c.id = cr.campaign_id LEFT JOIN runs parent ON parent.id = r.parent_run_id"
      " WHERE c.name = 'start-up' ORDER BY r.stress_ratio, r.seed");
  // Two stress ratios for each arrested parent, none for a parent that did not arrest.
  ASSERT_EQ(children.rows.size(), 2 * arrested.rows.size());
  for (const auto& child : children.rows) {
    EXPECT_EQ(child.at(3), "done");
    const json spec = json::parse(child.at(1));
    EXPECT_EQ(spec["start"]["kind"], "run");
    EXPECT_FALSE(spec.contains("N"));
    const std::string parent = child.at(4);
    ASSERT_FALSE(parent.empty()) << "the parent is recorded";
    // Named from the child's own run directory, where it runs: no path of this machine.
    EXPECT_EQ(spec["start"]["path"], "../" + parent + "/out");
    bool is_arrested_parent = false;
    for (const auto& p : arrested.rows) is_arrested_parent = is_arrested_parent || p.at(0) == parent;
    EXPECT_TRUE(is_arrested_parent) << parent;
    // The child's resolved config names its parent's final state.
    const fs::path out = fs::path(db() + ".runs") / child.at(0) / "out";
    const json resolved = json::parse(testing::read_text(out / "config.json"));
    EXPECT_EQ(resolved["start"]["parent"].get<std::string>().size(), 16u);
  }

  // query follows the path: the children of a parent, and a child's lineage.
  const std::string parent = arrested.rows.front().at(0);
  const auto kids = run_cli({"query", "--db", db(), "--children-of", parent, "--format", "csv"});
  ASSERT_EQ(kids.status, 0) << kids.err;
  EXPECT_EQ(count_lines(kids.out), 1 + 2) << kids.out;  // header and two children
  std::string child;
  for (const auto& row : children.rows) {
    if (row.at(4) == parent) child = row.at(0);
  }
  const auto path = run_cli({"query", "--db", db(), "--lineage", child, "--format", "csv"});
  ASSERT_EQ(path.status, 0) << path.err;
  EXPECT_EQ(count_lines(path.out), 1 + 2) << path.out;  // the parent and the child
  EXPECT_NE(path.out.find(parent), std::string::npos);
  EXPECT_NE(path.out.find(",parent\n"), std::string::npos) << "the runs listing has a parent column";

  // Launching again plans nothing new: the children are the same runs.
  ASSERT_EQ(launch("start-up", start_up()).status, 0);
  EXPECT_EQ(sql("SELECT count(*) FROM campaign_runs cr JOIN campaigns c ON c.id = cr.campaign_id"
                " WHERE c.name = 'start-up'").rows.at(0).at(0),
            std::to_string(children.rows.size()));
}

// The manager of a campaign of paths killed while its children run: resume finishes them, each
// once and with its parent.
TEST_F(CampaignPaths, AKilledManagerResumesWithTheLineageKept) {
  ASSERT_EQ(launch("prep", preparation()).status, 0);
  json children = start_up();
  children["duration_tc"] = 3000;  // children still running when the manager dies
  const fs::path config = write_config("start-up.json", children.dump());
  const std::string worker = "'^[^ ]*flowarrest run spec[.]json'";
  const auto r = testing::run_shell(
      testing::flowarrest_command({"campaign", "launch", config.string(), "--db", db(), "--quiet"}) +
          " & manager=$!; for i in $(seq 1 3000); do pgrep -P $manager -f " + worker +
          " >/dev/null && break; sleep 0.02; done; sleep 0.3; kill -9 $manager; wait $manager; " +
          testing::flowarrest_command({"campaign", "resume", "--db", db(), "--campaign", "start-up", "--quiet"}),
      dir_);
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  const auto children_rows = sql(
      "SELECT r.status, r.attempts >= 1, parent.hash IS NOT NULL FROM runs r JOIN campaign_runs cr ON cr.run_id = r.id"
      " JOIN campaigns c ON c.id = cr.campaign_id LEFT JOIN runs parent ON parent.id = r.parent_run_id"
      " WHERE c.name = 'start-up'");
  ASSERT_FALSE(children_rows.rows.empty());
  EXPECT_NE(sql("SELECT count(*) FROM runs WHERE error IS NOT NULL AND parent_run_id IS NOT NULL").rows.at(0).at(0), "0")
      << "a child was running when the manager died, and was requeued";
  for (const auto& row : children_rows.rows) {
    EXPECT_EQ(row.at(0), "done");
    EXPECT_EQ(row.at(2), "1") << "the parent survives the resume";
  }
  EXPECT_EQ(sql("SELECT count(*) FROM results res JOIN campaign_runs cr ON cr.run_id = res.run_id"
                " JOIN campaigns c ON c.id = cr.campaign_id WHERE c.name = 'start-up'").rows.at(0).at(0),
            std::to_string(children_rows.rows.size()))
      << "one result a child";
}

// Refinement in a campaign of paths: the likelihood design's new points get children of the
// parents' seeds only (the design asks for three a point; the parents have two), each with
// its parent.
TEST_F(CampaignPaths, RefinementAddsPointsWithTheParentsSeedsOnly) {
  ASSERT_EQ(launch("prep", preparation()).status, 0);
  json refined = start_up();
  refined["sweep"]["stress_ratio"] = {0.1, 0.8};  // at 0.1 the loaded packings stay arrested
  refined["duration_tc"] = 1500;
  refined["refinement"] = {{"design", "likelihood"}, {"tolerance", 0.001}, {"seeds", 3}, {"max_points", 2}};
  const fs::path config = write_config("start-up.json", refined.dump());
  const auto r = testing::run_shell(
      "timeout 600 " + testing::flowarrest_command({"campaign", "launch", config.string(), "--db", db()}), dir_);
  ASSERT_EQ(r.status, 0) << "the launch ends (124: it did not)\n" << r.err.substr(0, 2000);
  const auto children = sql(
      "SELECT r.stress_ratio, r.seed, parent.hash FROM runs r JOIN campaign_runs cr ON cr.run_id = r.id"
      " JOIN campaigns c ON c.id = cr.campaign_id LEFT JOIN runs parent ON parent.id = r.parent_run_id"
      " WHERE c.name = 'start-up'");
  std::set<std::string> ratios;
  for (const auto& child : children.rows) {
    EXPECT_FALSE(child.at(2).empty()) << "every child has its parent";
    EXPECT_LE(std::stoi(child.at(1)), 2) << "no seed beyond the parents' two";
    ratios.insert(child.at(0));
  }
  EXPECT_EQ(ratios.size(), 4u) << "the grid's two points and the two refinement added";
}

// A parent without a final state (done by a build that wrote none, or whose run directory was
// not restored with the database) gets no children, says so, and does not stop the others.
TEST_F(CampaignPaths, AParentWithoutItsFinalStateIsSkippedAndNamed) {
  ASSERT_EQ(launch("prep", preparation()).status, 0);
  const auto arrested = sql(
      "SELECT r.hash FROM runs r JOIN results res ON res.run_id = r.id WHERE r.stress_ratio = 0.1"
      " AND res.outcome = 'arrest' ORDER BY r.seed");
  ASSERT_EQ(arrested.rows.size(), 2u) << "both packings at 0.1 arrest";
  const std::string lost = arrested.rows.front().at(0);
  ASSERT_TRUE(fs::remove(fs::path(db() + ".runs") / lost / "out" / "final_state.bin"));

  const fs::path config = write_config("start-up.json", start_up().dump());
  const auto r = run_cli({"campaign", "launch", config.string(), "--db", db()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE((r.out + r.err).find(lost + " has no final_state.bin"), std::string::npos) << r.out << r.err;
  const auto parents = sql(
      "SELECT DISTINCT parent.hash FROM runs r JOIN runs parent ON parent.id = r.parent_run_id");
  ASSERT_EQ(parents.rows.size(), 1u) << "the other parent's children run";
  EXPECT_EQ(parents.rows.front().at(0), arrested.rows.back().at(0));
}

TEST_F(CampaignPaths, MissingParentsOrAStartInTheBaseAreRefused) {
  const auto no_parents = launch("start-up", start_up());
  testing::expect_usage_error(no_parents, {"parents.campaign", "no campaign 'prep' in the database"});
  json with_start = start_up();
  with_start["base"]["start"] = {{"kind", "random"}};
  testing::expect_usage_error(launch("with-start", with_start), {"base.start", "must be omitted with parents"});
  json bad_outcome = start_up();
  bad_outcome["parents"]["outcome"] = "jammed";
  testing::expect_usage_error(launch("bad-outcome", bad_outcome), {"parents.outcome"});
  const auto unknown = run_cli({"query", "--db", db(), "--lineage", "0123456789abcdef"});
  EXPECT_EQ(unknown.status, 2) << unknown.err;
}

}  // namespace
}  // namespace flowarrest
