// LAMMPS data files mutated from valid ones (truncated, tokens replaced, extreme masses and
// velocities, atoms far out of the cell, header counts, boxes and tilts that disagree with the
// atoms), each through the real `flowarrest run` and `flowarrest start`: every one still runs,
// or is refused by both with one line naming the file, and neither dies by a signal, hangs,
// nor leaves an output behind. A sound start whose dynamics diverge is a run recorded as
// failed, as any other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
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

// Few steps: the point is what the file does to the start, not the dynamics.
constexpr const char* kShortRun =
    R"({"start": {"kind": "data_file", "path": "case.data"}, "steps": 20, "sample_every": 10,
        "checkpoint_every_seconds": 0})";

// A random start small enough that every one of its tokens can be mutated in long mode.
constexpr const char* kSmallRandomStart = R"({"N": 16, "seed": 5, "start": {"kind": "random", "phi": 0.1}})";

// The parity packing's first `n` atoms in its own triclinic cell, with their velocities: a
// file LAMMPS wrote (image flags, velocities in another order than the atoms), small enough to
// fuzz whole.
std::string parity_packing_part(std::size_t n) {
  std::istringstream in(read_text(testing::source_path("tests/lammps/data.parity")));
  enum class Section { kHeader, kAtoms, kVelocities } section = Section::kHeader;
  std::set<std::string> kept;
  std::string out;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string first, second;
    words >> first >> second;
    if (second == "atoms" && section == Section::kHeader) {
      out += fmt::format("{} atoms\n", n);
      continue;
    }
    if (first == "Atoms") section = Section::kAtoms;
    if (first == "Velocities") section = Section::kVelocities;
    const bool data_line = !second.empty() && first != "Atoms" && first != "Velocities";
    if (data_line && section == Section::kAtoms) {
      if (kept.size() == n) continue;
      kept.insert(first);
    }
    if (data_line && section == Section::kVelocities && kept.count(first) == 0) continue;
    out += line + "\n";
  }
  return out;
}

// The header line that ends with `keyword` ("atoms", "xlo xhi", ...): where it stands, and
// the numbers before the keyword.
struct HeaderLine {
  std::size_t offset = std::string::npos, size = 0;
  std::vector<double> values;
};

HeaderLine header_line(const std::string& text, const std::string& keyword) {
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = text.substr(start, end - start);
    if (line.size() > keyword.size() && line.ends_with(" " + keyword)) {
      HeaderLine h{start, line.size(), {}};
      std::istringstream values(line.substr(0, line.size() - keyword.size()));
      for (double v; values >> v;) h.values.push_back(v);
      return h;
    }
    start = end + 1;
  }
  ADD_FAILURE() << "no header line '" << keyword << "'";
  return {};
}

std::string with_header(const std::string& text, const HeaderLine& h, const std::string& line) {
  return text.substr(0, h.offset) + line + text.substr(h.offset + h.size);
}

std::string numbers(const std::vector<double>& values) {
  std::string text;
  for (double v : values) text += fmt::format("{:.17g} ", v);
  return text;
}

// Counts that disagree with the sections, boxes of zero, negative or overflowing length, and
// tilts from a flip's edge to absurd, each computed from the file's own header.
std::vector<Mutation> header_mutations(const std::string& text) {
  std::vector<Mutation> cases;
  const HeaderLine atoms = header_line(text, "atoms");
  const auto n = static_cast<long long>(atoms.values.at(0));
  for (const std::string& count : {std::to_string(n + 1), std::to_string(n - 1), std::string("0"),
                                   std::to_string(2 * n), std::string("9223372036854775807"), std::string("-1")}) {
    cases.push_back({"atoms declared " + count, with_header(text, atoms, count + " atoms")});
  }
  const HeaderLine types = header_line(text, "atom types");
  for (const std::string& count : {std::string("0"), std::string("2"), std::string("1e3")}) {
    cases.push_back({"atom types declared " + count, with_header(text, types, count + " atom types")});
  }
  const char* const axes[] = {"x", "y", "z"};
  double lengths[3];
  for (int k = 0; k < 3; ++k) {
    const std::string keyword = fmt::format("{0}lo {0}hi", axes[k]);
    const HeaderLine b = header_line(text, keyword);
    const double lo = b.values.at(0), hi = b.values.at(1);
    lengths[k] = hi - lo;
    const std::vector<std::pair<std::string, std::vector<double>>> boxes = {
        {"zero length", {lo, lo}},           {"negative length", {hi, lo}},
        {"length 1e-300", {lo, lo + 1e-300}}, {"length 1e-3", {lo, lo + 1e-3}},
        {"length 1e300", {lo, lo + 1e300}},  {"length 2e308", {-1e308, 1e308}},
        {"length 1.5e308", {-1e308, 0.5e308}}, {"hi nan", {lo, std::nan("")}},
        {"hi inf", {lo, HUGE_VAL}}};
    for (const auto& [name, values] : boxes) {
      cases.push_back({keyword + ": " + name, with_header(text, b, numbers(values) + keyword)});
    }
  }
  const HeaderLine tilts = header_line(text, "xy xz yz");
  const char* const tilt_names[] = {"xy", "xz", "yz"};
  for (int k = 0; k < 3; ++k) {
    // xy and xz tilt along x, yz along y.
    const double along = k == 2 ? lengths[1] : lengths[0];
    for (const double tilt : {0.5 * along * (1 + 1e-12), -0.7 * along, 10 * along, 1e300, -1e300, std::nan(""), -HUGE_VAL}) {
      std::vector<double> values = tilts.values;
      values.at(k) = tilt;
      cases.push_back({fmt::format("tilt {} = {:.17g}", tilt_names[k], tilt),
                       with_header(text, tilts, numbers(values) + "xy xz yz")});
    }
  }
  return cases;
}

// The tokens of the first data line after the line that starts with `section`.
std::vector<Token> first_line_of(const std::string& text, const std::string& section) {
  std::size_t at = text.find("\n" + section);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no section " << section;
    return {};
  }
  for (at = text.find('\n', at + 1); at < text.size(); at = text.find('\n', at + 1)) {
    const std::size_t end = std::min(text.find('\n', at + 1), text.size());
    const std::vector<Token> line = testing::tokens_in(text, at + 1, end);
    if (!line.empty()) return line;
  }
  return {};
}

// Values that are finite but whose products are not (a mass, a moment of inertia, an
// energy), in every column of the first atom's line and of its velocities that they reach.
std::vector<Mutation> extreme_atom_values(const std::string& text) {
  const std::vector<Token> atom = first_line_of(text, "Atoms"), velocity = first_line_of(text, "Velocities");
  const std::vector<std::pair<std::string, Token>> columns = {
      {"diameter", atom.at(2)}, {"density", atom.at(3)}, {"vx", velocity.at(1)}, {"omegaz", velocity.at(6)}};
  std::vector<Mutation> cases;
  for (const auto& [name, token] : columns) {
    for (const std::string value : {"1e300", "1e-300", "1e155", "1e-155"}) {
      cases.push_back({name + " of the first atom = " + value, testing::replaced(text, token, value)});
    }
  }
  return cases;
}

class DataFileFuzzTest : public testing::CliScratchTest {
 protected:
  DataFileFuzzTest() : CliScratchTest("data_fuzz") {
    config_ = write_config("run.json", kShortRun);
    data_ = dir_ / "case.data";
    out_dir_ = dir_ / "out";
    start_out_ = dir_ / "start.data";
  }

  // The bases every test mutates: `flowarrest start`'s own file, and a part of LAMMPS's.
  std::vector<std::pair<std::string, std::string>> bases() const {
    const fs::path config = write_config("small.json", kSmallRandomStart);
    const fs::path written = dir_ / "small.data";
    const CliResult r = run_cli({"start", config.string(), "--out", written.string()});
    EXPECT_EQ(r.status, 0) << r.err;
    const std::string from_start = read_text(written);
    fs::remove(written);
    fs::remove(config);
    return {{"flowarrest start's file", from_start}, {"the parity packing's first 24 atoms", parity_packing_part(24)}};
  }

  struct Tally {
    long accepted = 0, refused = 0, diverged = 0;
  };

  // Both commands on one mutated file: the same verdict, one line naming the file when it is
  // refused, and nothing left but the inputs. A start may also be sound and its dynamics
  // diverge (a featherweight atom among touching ones): then the run is recorded as failed.
  void check(const Mutation& m, Tally* tally) const {
    SCOPED_TRACE(m.name);
    write_text(data_, m.text);
    bool run_accepted = false, start_accepted = false, diverged = false;
    {
      SCOPED_TRACE("flowarrest run");
      const CliResult run = run_shell({"run", config_.string(), "--out", out_dir_.string(), "--quiet"});
      diverged = run.status == 1;
      if (diverged) {
        expect_recorded_failure(run);
      } else {
        testing::expect_accepted_or_refused(run, data_.string(), &run_accepted);
      }
      if (run_accepted || diverged) {
        EXPECT_TRUE(fs::exists(out_dir_ / "summary.json"));
      }
    }
    {
      SCOPED_TRACE("flowarrest start");
      testing::expect_accepted_or_refused(run_shell({"start", config_.string(), "--out", start_out_.string()}),
                                          data_.string(), &start_accepted);
      if (start_accepted) {
        EXPECT_TRUE(fs::exists(start_out_));
      }
    }
    EXPECT_EQ(run_accepted || diverged, start_accepted) << "run and start must refuse the same starts";
    fs::remove_all(out_dir_);
    fs::remove(start_out_);
    EXPECT_EQ(testing::directory_names(dir_), (std::vector<std::string>{"case.data", "cli.stderr", "cli.stdout", "run.json"}))
        << "an output was left behind";
    ++(diverged ? tally->diverged : run_accepted ? tally->accepted : tally->refused);
  }

  // A run whose dynamics failed once it had stepped: one line, and the failure recorded in
  // DIR. One that fails before its first step had a start that was never sound: that is bad
  // input, which must be refused.
  void expect_recorded_failure(const CliResult& run) const {
    EXPECT_EQ(run.err.rfind("error: run failed: ", 0), 0u) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_FALSE(fs::exists(fs::path(out_dir_.string() + ".partial")));
    ASSERT_TRUE(fs::exists(out_dir_ / "summary.json")) << run.err;
    const nlohmann::json summary = nlohmann::json::parse(read_text(out_dir_ / "summary.json"));
    EXPECT_EQ(summary.at("status"), "failed");
    EXPECT_GE(summary.at("steps").get<long>(), 1) << "the start itself failed: " << run.err;
  }

  CliResult run_shell(std::initializer_list<std::string> args) const {
    return testing::run_shell(testing::with_timeout(testing::flowarrest_command(args)), dir_);
  }

  void check_all(const std::string& what, const std::vector<Mutation>& cases, Tally* tally) const {
    for (const Mutation& m : cases) {
      SCOPED_TRACE(what);
      check(m, tally);
      if (HasFatalFailure()) return;
    }
  }

  static void report(const Tally& t) {
    std::cout << fmt::format("[ fuzz ] {} accepted, {} refused, {} ran and diverged\n", t.accepted, t.refused,
                             t.diverged);
  }

  fs::path config_, data_, out_dir_, start_out_;
};

TEST_F(DataFileFuzzTest, TheBasesRun) {
  Tally tally;
  for (const auto& [name, text] : bases()) check({name, text}, &tally);
  EXPECT_EQ(tally.accepted, 2);
}

TEST_F(DataFileFuzzTest, TruncatedFilesAreRefusedOrStillValid) {
  Tally tally;
  std::uint64_t seed = 0x7a11;
  for (const auto& [name, text] : bases()) {
    check_all(name, testing::truncations(text, testing::tokens_of(text), 20, seed++), &tally);
  }
  report(tally);
  EXPECT_GT(tally.refused, 0);
}

TEST_F(DataFileFuzzTest, ReplacedTokensAreRefusedOrStillValid) {
  Tally tally;
  std::uint64_t seed = 0x70c3;
  for (const auto& [name, text] : bases()) {
    check_all(name, testing::token_replacements(text, testing::tokens_of(text), testing::kTokenReplacements, 4, seed),
              &tally);
    seed += 1000;
  }
  report(tally);
  EXPECT_GT(tally.refused, 0);
  EXPECT_GT(tally.accepted, 0);
}

TEST_F(DataFileFuzzTest, ExtremeMassesAndVelocitiesAreRefusedOrStillValid) {
  Tally tally;
  for (const auto& [name, text] : bases()) check_all(name, extreme_atom_values(text), &tally);
  report(tally);
  EXPECT_GT(tally.refused, 0);
  EXPECT_GT(tally.accepted, 0);
}

// An atom a few periods out of the cell is wrapped into it; one beyond LAMMPS's image flags
// (512 periods) is refused, since wrapping it would lose its digits.
TEST_F(DataFileFuzzTest, AtomsFarOutsideTheCellAreRefusedAndNearOnesWrapped) {
  for (const auto& [name, text] : bases()) {
    SCOPED_TRACE(name);
    const Token x = first_line_of(text, "Atoms").at(4);
    const HeaderLine bounds = header_line(text, "xlo xhi");
    const double lo = bounds.values.at(0), length = bounds.values.at(1) - lo;
    const double near_x = std::stod(text.substr(x.offset, x.size));
    Tally tally;
    for (const double out : {3 * length, -2 * length}) {
      check({fmt::format("x + {:.17g}", out), testing::replaced(text, x, fmt::format("{:.17g}", near_x + out))},
            &tally);
    }
    EXPECT_EQ(tally.accepted, 2);
    for (const double far : {1e4 * length, -1e4 * length, 1e300, -1e300}) {
      SCOPED_TRACE(fmt::format("x = {:.17g}", far));
      write_text(data_, testing::replaced(text, x, fmt::format("{:.17g}", lo + far)));
      testing::expect_usage_error(run_shell({"run", config_.string(), "--out", out_dir_.string(), "--quiet"}),
                                  {data_.string(), "outside the cell"});
      testing::expect_usage_error(run_shell({"start", config_.string(), "--out", start_out_.string()}),
                                  {data_.string(), "outside the cell"});
      EXPECT_FALSE(fs::exists(out_dir_) || fs::exists(start_out_));
      fs::remove_all(out_dir_);
      fs::remove(start_out_);
    }
  }
}

TEST_F(DataFileFuzzTest, HeadersThatDisagreeWithTheAtomsAreRefusedOrStillValid) {
  Tally tally;
  for (const auto& [name, text] : bases()) check_all(name, header_mutations(text), &tally);
  report(tally);
  EXPECT_GT(tally.refused, 0);
  EXPECT_GT(tally.accepted, 0);
}

}  // namespace
}  // namespace flowarrest
