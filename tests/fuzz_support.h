#pragma once
// Mutation cases generated from a valid input file (truncations, tokens replaced, bytes
// flipped) and the one verdict every bad input must get from the real binary. The cases are
// sampled with a seeded generator, the same on every run; FLOWARREST_FUZZ_LONG=1 runs them all.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_support.h"

namespace flowarrest::testing {

inline bool fuzz_long_mode() {
  const char* value = std::getenv("FLOWARREST_FUZZ_LONG");
  return value != nullptr && std::string(value) == "1";
}

// A draw in [0, n) from the generator's raw output: mt19937_64's sequence is fixed by the
// standard, the distributions' algorithms are not, and the sample must not depend on the
// standard library.
inline std::size_t draw_below(std::mt19937_64& rng, std::size_t n) { return static_cast<std::size_t>(rng() % n); }

// `wanted` distinct indices of 0..count-1 in increasing order, always the same for a seed; all
// of them in long mode.
inline std::vector<std::size_t> sample_indices(std::size_t count, std::size_t wanted, std::uint64_t seed) {
  std::vector<std::size_t> all(count);
  for (std::size_t i = 0; i < count; ++i) all[i] = i;
  if (fuzz_long_mode() || wanted >= count) return all;
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < wanted; ++i) std::swap(all[i], all[i + draw_below(rng, count - i)]);
  all.resize(wanted);
  std::sort(all.begin(), all.end());
  return all;
}

// A whitespace-separated word of a text, where it stands.
struct Token {
  std::size_t offset, size;
};

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// The tokens of text[from, to).
inline std::vector<Token> tokens_in(const std::string& text, std::size_t from, std::size_t to) {
  std::vector<Token> tokens;
  for (std::size_t i = from; i < to;) {
    if (is_blank(text[i])) {
      ++i;
      continue;
    }
    const std::size_t start = i;
    while (i < to && !is_blank(text[i])) ++i;
    tokens.push_back({start, i - start});
  }
  return tokens;
}

inline std::vector<Token> tokens_of(const std::string& text) { return tokens_in(text, 0, text.size()); }

// One generated input, named so that a failure says which it was.
struct Mutation {
  std::string name;
  std::string text;
};

// The places worth cutting a file at: before, inside and right after every token (mid-line,
// mid-number, and a number cut short that still reads as a number), and the very start.
inline std::vector<std::size_t> cut_points(const std::string& text, const std::vector<Token>& tokens) {
  std::set<std::size_t> points{0};
  for (const Token& t : tokens) {
    points.insert(t.offset);
    points.insert(t.offset + t.size / 2);
    points.insert(t.offset + t.size);
  }
  points.erase(text.size());  // the whole file is not a truncation
  return {points.begin(), points.end()};
}

inline std::vector<Mutation> truncations(const std::string& text, const std::vector<Token>& tokens,
                                         std::size_t wanted, std::uint64_t seed) {
  const std::vector<std::size_t> points = cut_points(text, tokens);
  std::vector<Mutation> cases;
  for (std::size_t i : sample_indices(points.size(), wanted, seed)) {
    cases.push_back({"truncated at byte " + std::to_string(points[i]), text.substr(0, points[i])});
  }
  return cases;
}

inline std::string replaced(const std::string& text, const Token& t, const std::string& by) {
  return text.substr(0, t.offset) + by + text.substr(t.offset + t.size);
}

// The line number (1-based) of a byte offset.
inline long line_at(const std::string& text, std::size_t offset) {
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n'));
}

// For each replacement, `wanted` sampled tokens (another sample for each) replaced by it.
inline std::vector<Mutation> token_replacements(const std::string& text, const std::vector<Token>& tokens,
                                                const std::vector<std::string>& replacements,
                                                std::size_t wanted, std::uint64_t seed) {
  std::vector<Mutation> cases;
  for (std::size_t r = 0; r < replacements.size(); ++r) {
    for (std::size_t i : sample_indices(tokens.size(), wanted, seed + r)) {
      const Token& t = tokens[i];
      cases.push_back({"line " + std::to_string(line_at(text, t.offset)) + ": '" + text.substr(t.offset, t.size) +
                           "' replaced by '" + replacements[r] + "'",
                       replaced(text, t, replacements[r])});
    }
  }
  return cases;
}

// Garbage, the non-finite values, an overflowing magnitude and the edge values that a reader
// must take apart from ordinary numbers.
inline const std::vector<std::string> kTokenReplacements = {
    "q7", "#", "nan", "-nan", "inf", "-inf", "1e300", "-1e300", "1e999", "0", "-1", "9223372036854775808"};

// Statuses of `timeout`: 124 when the command ended on its SIGTERM, 137 when it had to be
// killed (flowarrest run takes a first SIGTERM as a request to checkpoint at the next step).
inline bool hung(const CliResult& r) { return r.status == 124 || r.status == 137; }

inline void expect_no_crash_or_hang(const CliResult& r) {
  ASSERT_FALSE(hung(r)) << "hung (stopped by timeout)";
  ASSERT_FALSE(r.status == -1 || r.status > 128) << "died by a signal (status " << r.status << ")\n" << r.err;
}

// What a command that read bad input must do: exit 2 with one "error: " line naming the
// file. `accepted` is set when the input was still valid (exit 0).
inline void expect_accepted_or_refused(const CliResult& r, const std::string& file, bool* accepted) {
  *accepted = r.status == 0;
  if (r.status == 0) return;
  expect_no_crash_or_hang(r);
  if (::testing::Test::HasFatalFailure()) return;
  expect_usage_error(r, {file});
}

// The files in a directory with their contents, to show that a refused input changed nothing.
inline std::map<std::string, std::string> directory_contents(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string name = std::filesystem::relative(entry.path(), dir).string();
    files[name] = entry.is_regular_file() ? read_text(entry.path()) : std::string("<directory>");
  }
  return files;
}

inline std::vector<std::string> directory_names(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

// A command line under `timeout`, so that a hang fails the case instead of the suite.
inline std::string with_timeout(const std::string& command) { return "timeout -k 10 60 " + command; }

}  // namespace flowarrest::testing
