// `flowarrest query`'s filters: a value matches within 1e-12, as a config's decimal and the sum
// that made a refined point differ in the last bits; runs and state points alike.
#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "db/store.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;

db::ResultRecord result(const std::string& outcome) {
  db::ResultRecord r;
  r.outcome = outcome;
  r.measured.assign(db::kMeasuredNames.size(), {0.5, 0.01});
  r.summary_json = "{}";
  return r;
}

class QueryFilter : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir("query_filter");
    db::Store store = db::Store::open(db());
    const auto campaign = store.create_or_get_campaign("sweep", "{}");
    int run = 0;
    // mu_s 0.1 + 0.2 is 0.30000000000000004, not the 0.3 a user types.
    for (double mu_s : {0.1 + 0.2, 0.3 + 2e-12, 0.5}) {
      for (double ratio : {0.2, 0.4}) {
        for (std::int64_t seed = 1; seed <= 2; ++seed) {
          const auto id = store.add_run(campaign, "run" + std::to_string(++run), "{}", {mu_s, ratio, 1e-4, 500, seed}).first;
          store.mark_running(id, "host", 1);
          store.mark_done(id, result(ratio < 0.3 ? "arrest" : "flow"), {});
        }
      }
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string db() const { return (dir_ / "r.sqlite").string(); }

  // The rows of a csv query, header left out.
  std::vector<std::string> rows(std::initializer_list<std::string> filters) {
    std::vector<std::string> args{"query", "--db", db(), "--format", "csv"};
    args.insert(args.end(), filters);
    std::string command = testing::shell_quote(FLOWARREST_BINARY);
    for (const std::string& word : args) command.append(" ").append(testing::shell_quote(word));
    const testing::CliResult r = testing::run_shell(command, dir_);
    EXPECT_EQ(r.status, 0) << r.err;
    std::vector<std::string> lines;
    std::istringstream out(r.out);
    for (std::string line; std::getline(out, line);) lines.push_back(line);
    if (!lines.empty()) lines.erase(lines.begin());
    return lines;
  }

  fs::path dir_;
};

TEST_F(QueryFilter, RunsMatchAValueWithin1e12) {
  EXPECT_EQ(rows({"--mu-s", "0.3"}).size(), 4u) << "0.1 + 0.2 is 0.3; 0.3 + 2e-12 is not";
  EXPECT_EQ(rows({"--mu-s", "0.3", "--stress-ratio", "0.4"}).size(), 2u);
  EXPECT_EQ(rows({"--mu-s", "0.3", "--outcome", "arrest"}).size(), 2u);
  EXPECT_EQ(rows({"--mu-s", "0.3", "0.5", "--stress-ratio", "0.2"}).size(), 4u);
  EXPECT_EQ(rows({"--mu-s", "0.3000000000021"}).size(), 4u) << "within 1e-12 of 0.3 + 2e-12";
  EXPECT_TRUE(rows({"--mu-s", "0.31"}).empty());
}

TEST_F(QueryFilter, StatePointsMatchAValueWithin1e12) {
  const auto points = rows({"--state-points", "--mu-s", "0.3"});
  ASSERT_EQ(points.size(), 2u);
  EXPECT_NE(points[0].find("0.30000000000000004"), std::string::npos) << points[0];
  EXPECT_EQ(rows({"--state-points", "--mu-s", "0.3", "0.5", "--stress-ratio", "0.4"}).size(), 2u);
  EXPECT_EQ(rows({"--state-points", "--outcome", "flow"}).size(), 3u);
  EXPECT_TRUE(rows({"--state-points", "--stress-ratio", "0.3"}).empty());
}

}  // namespace
}  // namespace flowarrest
