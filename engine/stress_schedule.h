#pragma once
// Stress schedules: a stress-controlled run as a list of stages, each setting the applied
// pressure p_a and stress ratio tau_a/p_a, held or ramped linearly from where the previous
// stage left them, and ending after its duration or earlier, at arrest or at steady flow as
// the outcome detector judges it (docs/protocol-paths.md). Step-ups start an arrested packing,
// step-downs stop a flow, a sign change reverses the shear.
#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "engine/internal/binary_io_fwd.h"

namespace flowarrest {

enum class StageEnd {
  kDuration,    // after its steps
  kArrest,      // at confirmed arrest, or after its steps
  kSteadyFlow,  // at steady flow, or after its steps
};
// Each choice's name in a run config, the default first: one table for reading and writing.
inline constexpr std::array<std::pair<const char*, StageEnd>, 3> kStageEndNames{
    {{"duration", StageEnd::kDuration}, {"arrest", StageEnd::kArrest}, {"steady_flow", StageEnd::kSteadyFlow}}};
std::string to_string(StageEnd e);

struct AppliedStress {
  double pressure = 1e-4;
  double stress_ratio = 0;
};

struct StressStage {
  long steps = 0;        // its length, or at most that when it ends at an event
  AppliedStress target;  // held through the stage, or reached at its end by a ramp
  bool ramp = false;
  StageEnd until = StageEnd::kDuration;
};

// Where a staged run stands. Steps are the run's own, counted from 1; each stage knows the
// applied stress it started from (where the previous one ended, the protocol's own for the
// first).
class StressSchedule {
 public:
  StressSchedule(std::vector<StressStage> stages, AppliedStress initial);

  // The applied stress during `step` of the run, a step of the current stage: a held stage's
  // target, or on a ramp of n steps start (1 - k/n) + target k/n at its k-th step.
  AppliedStress stress_at(long step) const;
  // The step at which the current stage ends by its duration.
  long stage_last_step() const { return first_step_ - 1 + stage().steps; }
  // Ends the current stage after `step` (by its duration or an event); the next stage, if any,
  // starts from the stress applied then.
  void end_stage(long step);
  bool finished() const { return index_ >= stages_.size(); }
  std::size_t index() const { return index_; }
  const StressStage& stage() const { return stages_.at(index_); }
  long first_step() const { return first_step_; }  // of the current stage
  AppliedStress stage_start() const { return start_; }
  std::size_t size() const { return stages_.size(); }

  void save(engine::internal::BinaryWriter& w) const;
  void restore(engine::internal::BinaryReader& r);

 private:
  std::vector<StressStage> stages_;
  std::size_t index_ = 0;
  long first_step_ = 1;
  AppliedStress start_;
};

}  // namespace flowarrest
