#include "engine/stress_schedule.h"

#include <stdexcept>

#include "engine/internal/binary_io.h"

namespace flowarrest {

std::string to_string(StageEnd e) {
  for (const auto& [name, value] : kStageEndNames) {
    if (value == e) return name;
  }
  return "?";
}

StressSchedule::StressSchedule(std::vector<StressStage> stages, AppliedStress initial)
    : stages_(std::move(stages)), start_(initial) {
  for (const auto& s : stages_) {
    if (s.steps < 1) throw std::invalid_argument("a stress stage needs at least one step");
  }
}

AppliedStress StressSchedule::stress_at(long step) const {
  const StressStage& s = stage();
  if (!s.ramp) return s.target;
  // Weighted so that the ends are exact: the target itself at the stage's last step.
  const double f = static_cast<double>(step - first_step_ + 1) / static_cast<double>(s.steps);
  return {start_.pressure * (1 - f) + s.target.pressure * f,
          start_.stress_ratio * (1 - f) + s.target.stress_ratio * f};
}

void StressSchedule::end_stage(long step) {
  start_ = stress_at(step);
  ++index_;
  first_step_ = step + 1;
}

void StressSchedule::save(engine::internal::BinaryWriter& w) const {
  w.put<std::uint64_t>(index_);
  w.put(first_step_);
  w.put(start_.pressure);
  w.put(start_.stress_ratio);
}

void StressSchedule::restore(engine::internal::BinaryReader& r) {
  index_ = r.get<std::uint64_t>();
  first_step_ = r.get<long>();
  start_.pressure = r.get<double>();
  start_.stress_ratio = r.get<double>();
  if (index_ > stages_.size()) throw engine::internal::TruncatedData("stage index beyond the schedule");
}

}  // namespace flowarrest
