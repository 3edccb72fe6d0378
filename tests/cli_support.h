#pragma once
// Running the real `flowarrest` binary from tests.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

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

}  // namespace flowarrest::testing
