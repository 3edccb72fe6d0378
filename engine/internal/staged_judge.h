#pragma once
// The verdicts on a staged stress-controlled run (RunConfig::stages), stage by stage: the
// schedule's applied stress for each step, and a RunJudge per stage fed with the stage's own
// clock (its first sample, the state the previous stage left, at t = 0), so that each stage
// has its own outcome, arrest time and steady means. A stage ends after its steps, or at a
// sample that shows its `until` event (confirmed arrest; steady flow once it has lasted
// outcome.confirmation_tc).
#include <nlohmann/json.hpp>
#include <optional>

#include "engine/internal/binary_io_fwd.h"
#include "engine/observables.h"
#include "engine/run_config.h"
#include "engine/run_judge.h"
#include "engine/stress_schedule.h"

namespace flowarrest::engine::internal {

class StagedJudge {
 public:
  explicit StagedJudge(const RunConfig& config);  // config.stages must not be empty

  // The applied stress during `step` (a step of the current stage).
  AppliedStress stress_at(long step) const { return schedule_.stress_at(step); }
  // The stage and the applied stress of the sample at `step`: the schedule's start before the
  // first step.
  std::size_t stage_of_sample() const { return schedule_.index(); }
  AppliedStress stress_of_sample(long step) const;
  // Whether the current stage's steps end at `step`, which must then be sampled.
  bool ends_at(long step) const { return !schedule_.finished() && step == schedule_.stage_last_step(); }

  // Feeds the sample at `step` to the current stage, and ends the stage there when its steps
  // or its event say so.
  void add(const Sample& s);
  bool finished() const { return schedule_.finished(); }
  // At the run's end: a stage still open (the dynamics failed) ends with the last sample.
  void finish(const Sample& last, bool failed);
  // The last stage's verdict (valid once finished), and every stage's record for summary.json.
  const Judgement& last_judgement() const { return *last_; }
  const nlohmann::json& stages_json() const { return done_; }

  void save(BinaryWriter& w) const;
  void restore(BinaryReader& r);

 private:
  Sample on_stage_clock(const Sample& s) const;
  void close_stage(const Sample& s, const std::string& ended_by, bool failed);
  void open_stage(const Sample& first);

  double tc_;
  double confirmation_;  // simulation units
  StressSchedule schedule_;
  RunJudge judge_;
  RunConfig stage_config_;  // the config each stage's judge is made from
  double stage_t0_ = 0;     // the current stage's start, in the run's time
  nlohmann::json done_ = nlohmann::json::array();
  std::optional<Judgement> last_;
};

}  // namespace flowarrest::engine::internal
