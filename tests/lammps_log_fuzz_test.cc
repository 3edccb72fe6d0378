// The real LAMMPS log of tests/lammps mutated (truncated, the thermo table's tokens replaced)
// and judged by `flowarrest analyze-lammps`: each is still judged, or refused with one line
// naming the log, never by a signal or a hang, and a refused one leaves no --out file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_support.h"
#include "tests/fuzz_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::Mutation;
using testing::read_text;
using testing::Token;
using testing::write_text;

const std::string kLog = testing::source_path("tests/lammps/log.crosscheck");
const std::string kConfig = testing::source_path("tests/lammps/crosscheck.json");

// The tokens the thermo parser reads: from each header line starting with "Step" through its
// "Loop time" line. The rest of a log is prose the parser skips, whose tokens only the
// truncations need.
std::vector<Token> thermo_table_tokens(const std::string& text) {
  std::vector<Token> tokens;
  bool in_table = false;
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::vector<Token> line = testing::tokens_in(text, start, end);
    const auto first = [&] { return line.empty() ? std::string() : text.substr(line[0].offset, line[0].size); };
    if (first() == "Step") in_table = true;
    if (in_table) tokens.insert(tokens.end(), line.begin(), line.end());
    if (first() == "Loop") in_table = false;
    start = end + 1;
  }
  return tokens;
}

class LammpsLogFuzzTest : public testing::CliScratchTest {
 protected:
  LammpsLogFuzzTest() : CliScratchTest("log_fuzz"), text_(read_text(kLog)) {}

  struct Tally {
    long accepted = 0, refused = 0;
  };

  // One mutated log: judged (a verdict in --out) or refused with one line naming it, and
  // nothing else left in the scratch directory.
  void check(const Mutation& m, Tally* tally) const {
    SCOPED_TRACE(m.name);
    const fs::path log = dir_ / "case.log", out = dir_ / "verdict.json";
    write_text(log, m.text);
    const CliResult r = testing::run_shell(
        testing::with_timeout(
            testing::flowarrest_command({"analyze-lammps", log.string(), "--config", kConfig, "--out", out.string()})),
        dir_);
    bool accepted = false;
    testing::expect_accepted_or_refused(r, log.string(), &accepted);
    if (accepted) {
      ASSERT_TRUE(fs::exists(out));
      EXPECT_NO_THROW(nlohmann::json::parse(read_text(out))) << "--out is not JSON";
      fs::remove(out);
    }
    EXPECT_EQ(testing::directory_names(dir_), (std::vector<std::string>{"case.log", "cli.stderr", "cli.stdout"}))
        << "an output was left behind";
    ++(accepted ? tally->accepted : tally->refused);
  }

  void check_all(const std::vector<Mutation>& cases, Tally* tally) const {
    for (const Mutation& m : cases) {
      check(m, tally);
      if (HasFatalFailure()) return;
    }
    std::cout << fmt::format("[ fuzz ] {} accepted, {} refused\n", tally->accepted, tally->refused);
  }

  std::string text_;
};

TEST_F(LammpsLogFuzzTest, TheLogIsJudged) {
  Tally tally;
  check({"the log as it is", text_}, &tally);
  EXPECT_EQ(tally.accepted, 1);
}

TEST_F(LammpsLogFuzzTest, TruncatedLogsAreRefusedOrStillJudged) {
  Tally tally;
  check_all(testing::truncations(text_, testing::tokens_of(text_), 24, 0x1091), &tally);
  EXPECT_GT(tally.refused, 0);
}

TEST_F(LammpsLogFuzzTest, ReplacedTokensAreRefusedOrStillJudged) {
  Tally tally;
  check_all(testing::token_replacements(text_, thermo_table_tokens(text_), testing::kTokenReplacements, 6, 0x1092),
            &tally);
  EXPECT_GT(tally.refused, 0);
  EXPECT_GT(tally.accepted, 0);
}

}  // namespace
}  // namespace flowarrest
