#pragma once
// Running the real `flowarrest` binary from tests.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace flowarrest::testing {

struct CliResult {
  int status = -1;  // exit status, or -1 when the program did not exit normally
  std::string out, err;
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string shell_quote(const std::string& arg) {
  std::string quoted = "'";
  for (char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

inline std::string flowarrest_command(std::initializer_list<std::string> args) {
  std::string command = shell_quote(FLOWARREST_BINARY);
  for (const std::string& word : args) command.append(" ").append(shell_quote(word));
  return command;
}

// Runs a shell command line with stdin empty, capturing stdout and stderr in `scratch`.
inline CliResult run_shell(const std::string& command, const std::filesystem::path& scratch) {
  const auto out = scratch / "cli.stdout", err = scratch / "cli.stderr";
  const std::string line = "{ " + command + " ; } </dev/null >" + shell_quote(out.string()) +
                           " 2>" + shell_quote(err.string());
  const int wait_status = std::system(line.c_str());
  CliResult result;
  result.status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
  result.out = read_text(out);
  result.err = read_text(err);
  return result;
}

// Status 2 and a single "error: ..." line on stderr that contains every fragment: how every
// command reports bad input.
inline void expect_usage_error(const CliResult& r, std::initializer_list<std::string> fragments = {}) {
  EXPECT_EQ(r.status, 2) << r.err;
  std::vector<std::string> lines;
  std::istringstream err(r.err);
  for (std::string line; std::getline(err, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 1u) << "stderr:\n" << r.err;
  EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
  for (const std::string& fragment : fragments) {
    EXPECT_NE(lines[0].find(fragment), std::string::npos)
        << "'" << fragment << "' missing from: " << lines[0];
  }
}

// A config a command must refuse, with the data file it names (written as bad.data when not
// empty) and the fragments its one-line error must hold.
struct BadConfig {
  std::string name;
  std::string config;
  std::string data_file;
  std::vector<std::string> fragments;
};
inline void PrintTo(const BadConfig& b, std::ostream* os) { *os << b.name; }
inline std::string bad_config_name(const ::testing::TestParamInfo<BadConfig>& info) { return info.param.name; }

// A fixture with a scratch directory of its own, named after the test and removed after it,
// in which the real binary runs.
class CliScratchTest : public ::testing::Test {
 protected:
  explicit CliScratchTest(const std::string& prefix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = prefix + "_" + info->test_suite_name() + "_" + info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = scratch_dir(name);
  }
  ~CliScratchTest() override { std::filesystem::remove_all(dir_); }

  // Runs the real binary with `args`, stdin empty.
  CliResult run_cli(std::initializer_list<std::string> args) const {
    return run_shell(flowarrest_command(args), dir_);
  }
  std::filesystem::path write_config(const std::string& name, const std::string& text) const {
    write_text(dir_ / name, text);
    return dir_ / name;
  }

  // Runs `flowarrest COMMAND bad.json --out OUT` and expects exit status 2 and one line naming
  // the config and every fragment of `bad`.
  void expect_refused(const BadConfig& bad, const std::string& command, const std::filesystem::path& out) const {
    const std::filesystem::path config = write_config("bad.json", bad.config);
    if (!bad.data_file.empty()) write_text(dir_ / "bad.data", bad.data_file);
    const CliResult r = run_cli({command, config.string(), "--out", out.string()});
    expect_usage_error(r, {config.string()});
    for (const std::string& fragment : bad.fragments) {
      EXPECT_NE(r.err.find(fragment), std::string::npos) << "'" << fragment << "' missing from: " << r.err;
    }
  }

  std::filesystem::path dir_;
};

}  // namespace flowarrest::testing
