#include "engine/internal/staged_judge.h"

#include <stdexcept>

#include "engine/internal/binary_io.h"

namespace flowarrest::engine::internal {

using nlohmann::json;

namespace {

AppliedStress initial_stress(const RunConfig& config) {
  const auto& s = std::get<StressControlled>(config.protocol);
  return {s.pressure, s.stress_ratio};
}

}  // namespace

StagedJudge::StagedJudge(const RunConfig& config)
    : tc_(collision_time(config.contact)),
      confirmation_(config.outcome.confirmation_tc * tc_),
      schedule_(config.stages, initial_stress(config)),
      judge_(config),
      stage_config_(config) {
  if (config.stages.empty()) throw std::invalid_argument("StagedJudge: the run has no stages");
}

AppliedStress StagedJudge::stress_of_sample(long step) const {
  if (schedule_.finished()) return schedule_.stage_start();
  return step < schedule_.first_step() ? schedule_.stage_start() : schedule_.stress_at(step);
}

Sample StagedJudge::on_stage_clock(const Sample& s) const {
  Sample shifted = s;
  shifted.time -= stage_t0_;
  return shifted;
}

void StagedJudge::add(const Sample& s) {
  if (schedule_.finished()) return;
  judge_.set_applied_pressure(stress_of_sample(s.step).pressure);
  judge_.add(on_stage_clock(s));
  const StressStage& stage = schedule_.stage();
  std::string ended_by;
  if (stage.until == StageEnd::kArrest && judge_.arrest_confirmed()) {
    ended_by = "arrest";
  } else if (stage.until == StageEnd::kSteadyFlow && s.time - stage_t0_ >= confirmation_ &&
             judge_.flowing_steadily()) {
    ended_by = "steady_flow";
  } else if (s.step == schedule_.stage_last_step()) {
    ended_by = "duration";
  }
  if (ended_by.empty()) return;
  close_stage(s, ended_by, false);
  if (!schedule_.finished()) open_stage(s);
}

void StagedJudge::finish(const Sample& last, bool failed) {
  if (!schedule_.finished()) close_stage(last, failed ? "failure" : "end of run", failed);
}

void StagedJudge::close_stage(const Sample& s, const std::string& ended_by, bool failed) {
  const Judgement j = judge_.judge(s.time - stage_t0_, failed);
  const StressStage& stage = schedule_.stage();
  const AppliedStress end = stress_of_sample(s.step);
  json record = judgement_json(j, tc_);
  record.update({{"stage", schedule_.index()},
                 {"first_step", schedule_.first_step()},
                 {"last_step", s.step},
                 {"from_tc", stage_t0_ / tc_},
                 {"to_tc", s.time / tc_},
                 {"ended_by", ended_by},
                 {"ramp", stage.ramp},
                 {"until", to_string(stage.until)},
                 {"applied_at_end", {{"pressure", end.pressure}, {"stress_ratio", end.stress_ratio}}}});
  done_.push_back(record);
  last_ = j;
  schedule_.end_stage(s.step);
}

// The next stage starts from the state the previous one left: its sample is the new stage's
// first, at t = 0 on the stage's clock.
void StagedJudge::open_stage(const Sample& first) {
  stage_t0_ = first.time;
  judge_ = RunJudge(stage_config_);
  judge_.set_applied_pressure(schedule_.stress_at(schedule_.first_step()).pressure);
  judge_.add(on_stage_clock(first));
}

void StagedJudge::save(BinaryWriter& w) const {
  judge_.save(w);
  schedule_.save(w);
  w.put(stage_t0_);
  w.put_string(done_.dump());
}

void StagedJudge::restore(BinaryReader& r) {
  judge_.restore(r);
  schedule_.restore(r);
  stage_t0_ = r.get<double>();
  done_ = json::parse(r.get_string(), nullptr, /*allow_exceptions=*/false);
  if (!done_.is_array()) throw TruncatedData("the finished stages are not a JSON array");
}

}  // namespace flowarrest::engine::internal
