// Checkpoints: a resumed run writes the same bytes as an uninterrupted one, SIGTERM leaves a
// usable checkpoint, and a corrupt or mismatched checkpoint is refused without losing the run.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/checkpoint.h"
#include "engine/run.h"
#include "engine/run_config.h"
#include "tests/cli_support.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using testing::read_text;

const char* kStressRun = R"({"N": 200, "seed": 3, "start": {"kind": "random", "phi": 0.1},
  "contact": {"mu_s": 0.3},
  "protocol": {"kind": "stress", "pressure": 1e-4, "stress_ratio": 0.5},
  "steps": 30000, "sample_every": 100, "dump_every": 4000})";

const char* kShearRun = R"({"N": 200, "seed": 4, "start": {"kind": "random", "phi": 0.3},
  "protocol": {"kind": "shear_rate", "shear_rate": 0.05},
  "steps": 6000, "sample_every": 100, "dump_every": 1000, "checkpoint_every": 1000})";

// summary.json without its wall-clock figures and the memory held (a resumed run allocates
// its vectors afresh, to size, where the uninterrupted one grew them).
nlohmann::json reproducible_summary(const fs::path& dir) {
  auto j = nlohmann::json::parse(read_text(dir / "summary.json"));
  j.erase("wall_seconds");
  j.erase("particle_steps_per_second");
  j.erase("memory_bytes_per_particle");
  return j;
}

void expect_same_results(const fs::path& a, const fs::path& b) {
  for (const char* file : {"timeseries.csv", "dump.lammpstrj", "config.json"}) {
    const std::string text = read_text(a / file);
    ASSERT_FALSE(text.empty()) << file;
    EXPECT_TRUE(text == read_text(b / file)) << file << " differs";
  }
  EXPECT_EQ(reproducible_summary(a), reproducible_summary(b));
}

// Runs `config` once straight through and once stopped after `stop_step` and resumed. The stop
// is requested from on_sample (at a sample step) or, with any_step, from on_step.
void check_resume_is_bit_identical(const char* text, long stop_step, const std::string& name,
                                   bool any_step = false) {
  const RunConfig config = parse_run_config(text, name + ".json");
  const fs::path dir = testing::scratch_dir("checkpoint_" + name);
  run_to_directory(config, dir / "straight");

  std::atomic<bool> stop{false};
  RunOptions options;
  options.stop_requested = &stop;
  if (any_step) {
    options.on_step = [&](long step) { stop = step >= stop_step; };
  } else {
    options.on_sample = [&](const Sample& s, long) { stop = s.step >= stop_step; };
  }
  const RunResult first = run_to_directory(config, dir / "resumed", options);
  ASSERT_TRUE(first.interrupted);
  EXPECT_EQ(first.steps, stop_step);
  ASSERT_TRUE(fs::exists(checkpoint_path(dir / "resumed")));
  EXPECT_FALSE(fs::exists(dir / "resumed"));

  RunOptions resume;
  resume.resume = true;
  long first_step = -1;
  resume.on_start = [&](long step) { first_step = step; };
  const RunResult second = run_to_directory(config, dir / "resumed", resume);
  EXPECT_EQ(first_step, stop_step);
  EXPECT_FALSE(second.interrupted);
  EXPECT_FALSE(fs::exists(partial_directory(dir / "resumed")));
  EXPECT_FALSE(fs::exists(dir / "resumed" / "checkpoint.bin"));
  expect_same_results(dir / "straight", dir / "resumed");
  fs::remove_all(dir);
}

TEST(Checkpoint, StressRunResumesBitIdentically) {
  check_resume_is_bit_identical(kStressRun, 12300, "stress");
}

TEST(Checkpoint, ShearRunWithPeriodicCheckpointsResumesBitIdentically) {
  check_resume_is_bit_identical(kShearRun, 2500, "shear");
}

// A stop is honoured at the step it is requested, not at the next sample: the checkpoint of a
// step without a full tally resumes bit for bit too (the final sample comes from the
// checkpoint, not from the state).
TEST(Checkpoint, StopBetweenSamplesResumesBitIdentically) {
  check_resume_is_bit_identical(kStressRun, 12345, "stress_between", true);
  check_resume_is_bit_identical(kShearRun, 2501, "shear_between", true);
}

// --resume must not silently replace a directory that already holds results.
TEST(Checkpoint, ResumeRefusesAnExistingOutputDirectory) {
  const RunConfig config = parse_run_config(kShearRun, "shear.json");
  const fs::path dir = testing::scratch_dir("checkpoint_resume_existing");
  std::atomic<bool> stop{false};
  RunOptions options;
  options.stop_requested = &stop;
  options.on_step = [&](long step) { stop = step >= 1500; };
  ASSERT_TRUE(run_to_directory(config, dir / "out", options).interrupted);
  fs::create_directories(dir / "out");
  testing::write_text(dir / "out" / "keep.txt", "earlier results\n");
  RunOptions resume;
  resume.resume = true;
  EXPECT_THROW(run_to_directory(config, dir / "out", resume), OutputError);
  EXPECT_TRUE(fs::exists(dir / "out" / "keep.txt"));
  EXPECT_TRUE(fs::exists(checkpoint_path(dir / "out")));
  resume.overwrite = true;
  EXPECT_FALSE(run_to_directory(config, dir / "out", resume).interrupted);
  EXPECT_FALSE(fs::exists(dir / "out" / "keep.txt"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  fs::remove_all(dir);
}

// A periodic checkpoint that cannot be written (here a directory is in the way of its
// temporary file) is logged and the run completes; a requested one that fails is an error.
TEST(Checkpoint, FailedPeriodicCheckpointDoesNotStopTheRun) {
  const RunConfig config = parse_run_config(kShearRun, "shear.json");
  const fs::path dir = testing::scratch_dir("checkpoint_unwritable");
  fs::path out = dir / "out";
  RunOptions options;
  options.on_start = [&](long) {
    fs::create_directories(partial_directory(out) / "checkpoint.bin.tmp" / "x");
  };
  const RunResult r = run_to_directory(config, out, options);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.steps, config.steps);
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "checkpoint.bin"));

  std::atomic<bool> stop{false};
  options.stop_requested = &stop;
  options.on_step = [&](long step) { stop = step >= 500; };
  out = dir / "again";
  EXPECT_THROW(run_to_directory(config, out, options), CheckpointError);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(partial_directory(out)));
  fs::remove_all(dir);
}

// A run interrupted by SIGTERM from outside, resumed through the command line.
class CheckpointCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // Own directory per test: ctest runs tests in parallel processes.
    dir_ = testing::scratch_dir(std::string("checkpoint_cli_") +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
    testing::write_text(dir_ / "run.json", kStressRun);
    // Start the run, wait until it has sampled, then send SIGTERM.
    const std::string run = testing::flowarrest_command({"run", (dir_ / "run.json").string(), "--out",
                                                         (dir_ / "out").string(), "--quiet"});
    const std::string series = testing::shell_quote((dir_ / "out.partial" / "timeseries.csv").string());
    interrupted_ = testing::run_shell(
        run + " & pid=$!; for i in $(seq 1 2000); do [ $(wc -l < " + series +
            " 2>/dev/null || echo 0) -gt 20 ] && break; sleep 0.005; done; kill -TERM $pid; wait $pid",
        dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path checkpoint() const { return dir_ / "out.partial" / "checkpoint.bin"; }
  testing::CliResult resume() const {
    return testing::run_shell(testing::flowarrest_command({"run", "--resume", (dir_ / "out").string(), "--quiet"}), dir_);
  }

  fs::path dir_;
  testing::CliResult interrupted_;
};

TEST_F(CheckpointCli, SigtermLeavesAUsableCheckpoint) {
  ASSERT_EQ(interrupted_.status, 3) << interrupted_.err;
  EXPECT_NE(interrupted_.err.find("--resume"), std::string::npos) << interrupted_.err;
  ASSERT_TRUE(fs::exists(checkpoint()));
  // A fresh start over it is refused rather than discarding the work.
  const auto again = testing::run_shell(
      testing::flowarrest_command({"run", (dir_ / "run.json").string(), "--out", (dir_ / "out").string()}), dir_);
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  ASSERT_TRUE(fs::exists(checkpoint()));

  const auto resumed = resume();
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  run_to_directory(parse_run_config(kStressRun, "run.json"), dir_ / "straight");
  expect_same_results(dir_ / "straight", dir_ / "out");
}

TEST_F(CheckpointCli, CorruptTruncatedOrMismatchedCheckpointsAreRefused) {
  ASSERT_EQ(interrupted_.status, 3) << interrupted_.err;
  const std::string good = read_text(checkpoint());
  const std::string config = read_text(dir_ / "out.partial" / "config.json");
  struct Damage {
    const char* name;
    std::string checkpoint, config, expected;
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  std::string mismatched = config;
  mismatched.replace(mismatched.find("\"seed\": 3"), 9, "\"seed\": 9");
  const Damage cases[] = {
      {"flipped byte", flipped, config, "checksum mismatch"},
      {"truncated", good.substr(0, good.size() - 100), config, "size mismatch"},
      {"not a checkpoint", "hello", config, "not a flowarrest checkpoint"},
      {"torn header", good.substr(0, 20), config, "truncated header"},
      {"other config", good, mismatched, "another config"},
  };
  for (const Damage& d : cases) {
    testing::write_text(checkpoint(), d.checkpoint);
    testing::write_text(dir_ / "out.partial" / "config.json", d.config);
    const auto r = resume();
    EXPECT_EQ(r.status, 2) << d.name << ": " << r.err;
    EXPECT_NE(r.err.find(d.expected), std::string::npos) << d.name << ": " << r.err;
    EXPECT_NE(r.err.find("checkpoint.bin"), std::string::npos) << d.name << ": " << r.err;
    // Nothing is lost: the damaged files stay for inspection, no result appears.
    EXPECT_EQ(read_text(checkpoint()), d.checkpoint) << d.name;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << d.name;
  }
  // Restored, it resumes.
  testing::write_text(checkpoint(), good);
  testing::write_text(dir_ / "out.partial" / "config.json", config);
  EXPECT_EQ(resume().status, 0);
}

// A checkpoint that cannot be put in place leaves no temporary file behind and no checkpoint.
TEST(CheckpointFile, FailedWriteLeavesNoTemporaryFile) {
  const fs::path dir = testing::scratch_dir("checkpoint_file_fail");
  fs::create_directories(dir / "c.bin" / "occupied");  // rename onto a non-empty directory fails
  EXPECT_THROW(write_checkpoint_file(dir / "c.bin", "payload"), CheckpointError);
  EXPECT_FALSE(fs::exists(dir / "c.bin.tmp"));
  EXPECT_THROW(write_checkpoint_file(dir / "missing" / "c.bin", "payload"), CheckpointError);
  fs::remove_all(dir);
}

TEST(CheckpointFile, RoundTripAndVersionCheck) {
  const fs::path dir = testing::scratch_dir("checkpoint_file");
  write_checkpoint_file(dir / "c.bin", std::string("payload\0with zero", 17));
  EXPECT_EQ(read_checkpoint_file(dir / "c.bin"), std::string("payload\0with zero", 17));
  EXPECT_FALSE(fs::exists(dir / "c.bin.tmp"));
  std::string bytes = read_text(dir / "c.bin");
  bytes[8] = static_cast<char>(kCheckpointFormatVersion + 1);  // the version field
  testing::write_text(dir / "c.bin", bytes);
  EXPECT_THROW(read_checkpoint_file(dir / "c.bin"), CheckpointError);
  EXPECT_THROW(read_checkpoint_file(dir / "missing.bin"), CheckpointError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace flowarrest
