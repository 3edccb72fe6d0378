// What `flowarrest run --resume` reads back, damaged: the checkpoint of a real interrupted run
// truncated and with bytes flipped, and the resolved config.json beside it truncated, not JSON
// or with a leaf of the wrong type. Each is refused with one line naming the damaged file,
// and nothing in the interrupted run's directory changes.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "tests/cli_support.h"
#include "tests/fuzz_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CliResult;
using testing::Mutation;
using testing::read_text;
using testing::write_text;

// Stress control, so that the checkpoint holds the judge's state too, and a dump, so that it
// holds the dump's length; far too long to end before it is interrupted.
constexpr const char* kLongRun = R"({"N": 60, "seed": 3, "start": {"kind": "random", "phi": 0.15},
  "contact": {"mu_s": 0.3},
  "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": 0.5},
  "steps": 10000000, "sample_every": 10, "dump_every": 50, "checkpoint_every_seconds": 0})";

class CheckpointFuzzTest : public testing::CliScratchTest {
 protected:
  CheckpointFuzzTest() : CliScratchTest("checkpoint_fuzz") {}

  void SetUp() override {
    write_config("run.json", kLongRun);
    const CliResult interrupted = interrupted_once_sampled(
        {"run", (dir_ / "run.json").string(), "--out", out_dir().string(), "--quiet"}, 10);
    ASSERT_EQ(interrupted.status, 3) << interrupted.err;
    ASSERT_TRUE(fs::exists(checkpoint()));
    good_checkpoint_ = read_text(checkpoint());
    good_config_ = read_text(config());
  }

  // Runs the command until the time series has more than `rows` lines, then sends SIGTERM:
  // the run then writes its checkpoint and exits with status 3.
  CliResult interrupted_once_sampled(std::initializer_list<std::string> args, long rows) const {
    const std::string series = testing::shell_quote((partial() / "timeseries.csv").string());
    return testing::run_shell(testing::flowarrest_command(args) + " & pid=$!; for i in $(seq 1 4000); do [ $(wc -l < " +
                                  series + " 2>/dev/null || echo 0) -gt " + std::to_string(rows) +
                                  " ] && break; sleep 0.005; done; kill -TERM $pid; wait $pid",
                              dir_);
  }

  fs::path out_dir() const { return dir_ / "out"; }
  fs::path partial() const { return dir_ / "out.partial"; }
  fs::path checkpoint() const { return partial() / "checkpoint.bin"; }
  fs::path config() const { return partial() / "config.json"; }

  // One resume from damaged files: refused with one line naming `named`, and the interrupted
  // run's directory exactly as it was, damage included (nothing rewritten, nothing added).
  void expect_refused(const std::string& name, const std::string& checkpoint_bytes, const std::string& config_text,
                      const fs::path& named) const {
    SCOPED_TRACE(name);
    write_text(checkpoint(), checkpoint_bytes);
    write_text(config(), config_text);
    const auto before = testing::directory_contents(partial());
    const CliResult r = testing::run_shell(
        testing::with_timeout(testing::flowarrest_command({"run", "--resume", out_dir().string(), "--quiet"})), dir_);
    testing::expect_no_crash_or_hang(r);
    if (HasFatalFailure()) return;
    testing::expect_usage_error(r, {named.string()});
    EXPECT_FALSE(fs::exists(out_dir())) << "a result appeared";
    const bool unchanged = testing::directory_contents(partial()) == before;
    EXPECT_TRUE(unchanged) << "the interrupted run's directory changed";
  }

  // Once the damage is undone the run resumes (and is interrupted again): the refusals were
  // the damage's.
  void expect_resumes_when_restored() const {
    write_text(checkpoint(), good_checkpoint_);
    write_text(config(), good_config_);
    const std::string series = read_text(partial() / "timeseries.csv");
    const long rows = static_cast<long>(std::count(series.begin(), series.end(), '\n'));
    const CliResult r = interrupted_once_sampled({"run", "--resume", out_dir().string(), "--quiet"}, rows + 2);
    EXPECT_EQ(r.status, 3) << r.err;
  }

  std::string good_checkpoint_, good_config_;
};

TEST_F(CheckpointFuzzTest, TruncatedCheckpointsAreRefusedAndKept) {
  for (std::size_t k = 0; k < 16; ++k) {
    const std::size_t size = good_checkpoint_.size() * k / 16;
    expect_refused(fmt::format("checkpoint truncated to {}/16 ({} of {} bytes)", k, size, good_checkpoint_.size()),
                   good_checkpoint_.substr(0, size), good_config_, checkpoint());
    if (HasFatalFailure()) return;
  }
  expect_resumes_when_restored();
}

TEST_F(CheckpointFuzzTest, CheckpointsWithAFlippedByteAreRefusedAndKept) {
  std::mt19937_64 rng(0xc4ec);
  const int flips = testing::fuzz_long_mode() ? 2048 : 16;
  for (int n = 0; n < flips; ++n) {
    const std::size_t at = testing::draw_below(rng, good_checkpoint_.size());
    const auto mask = static_cast<char>(1 + testing::draw_below(rng, 255));
    std::string damaged = good_checkpoint_;
    damaged[at] = static_cast<char>(damaged[at] ^ mask);
    expect_refused(fmt::format("byte {} of {} xor {:#04x}", at, damaged.size(), static_cast<unsigned char>(mask)),
                   damaged, good_config_, checkpoint());
    if (HasFatalFailure()) return;
  }
  expect_resumes_when_restored();
}

// Every leaf of a JSON document, by its path of keys.
void collect_leaves(const json& node, const json::json_pointer& at, std::vector<json::json_pointer>* leaves) {
  if (node.is_object()) {
    for (const auto& [key, value] : node.items()) collect_leaves(value, at / key, leaves);
  } else {
    leaves->push_back(at);
  }
}

// The config with one leaf of another type: every leaf once (a number or a flag becomes a
// string, a string a number), and a sample of them null and an array as well.
std::vector<Mutation> wrong_type_leaves(const std::string& text, std::size_t wanted, std::uint64_t seed) {
  const json config = json::parse(text);
  std::vector<json::json_pointer> leaves;
  collect_leaves(config, json::json_pointer(), &leaves);
  std::vector<Mutation> cases;
  auto add = [&](const json::json_pointer& leaf, const json& wrong) {
    json damaged = config;
    damaged[leaf] = wrong;
    cases.push_back({fmt::format("{} set to {}", leaf.to_string(), wrong.dump()), damaged.dump(2) + "\n"});
  };
  for (const json::json_pointer& leaf : leaves) add(leaf, config.at(leaf).is_string() ? json(7) : json("seven"));
  for (std::size_t i : testing::sample_indices(leaves.size(), wanted, seed)) {
    add(leaves[i], json(nullptr));
    add(leaves[i], json::array());
  }
  return cases;
}

TEST_F(CheckpointFuzzTest, DamagedResolvedConfigsAreRefusedAndKept) {
  std::vector<Mutation> cases = {{"empty", ""}, {"not JSON", "not json\n"}, {"a JSON array", "[1, 2]\n"},
                                 {"binary", good_checkpoint_.substr(0, 64)}};
  // Cut anywhere before its closing brace, the object is never whole.
  const std::size_t closing = good_config_.rfind('}');
  const std::string before_closing = good_config_.substr(0, closing);
  for (const Mutation& m : testing::truncations(good_config_, testing::tokens_of(before_closing), 8, 0xc0f1)) {
    cases.push_back(m);
  }
  for (const Mutation& m : wrong_type_leaves(good_config_, 4, 0xc0f2)) cases.push_back(m);
  for (const Mutation& m : cases) {
    expect_refused("config.json " + m.name, good_checkpoint_, m.text, config());
    if (HasFatalFailure()) return;
  }
  expect_resumes_when_restored();
}

}  // namespace
}  // namespace flowarrest
