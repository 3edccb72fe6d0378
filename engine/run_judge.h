#pragma once
// The verdict on a stress-controlled run from its samples: the online outcome detector
// (outcome.h) fed with the inertial number at the applied pressure, and the steady-state
// means (steady_state.h) over the arrested plateau or the flowing window. One class, so that
// a flowarrest run (run.cc) and a run of another code read from its log (flowarrest
// analyze-lammps) are judged by the same rules:
//   * samples are fed in time order; a sample whose dynamics failed (dynamics_failure) is not
//     fed, and the run ends there with the outcome "failed";
//   * with outcome.stop_at_arrest the run ends once arrest is confirmed (stop_early());
//   * at the end, the steady means are taken over [t_arrest, t_end] for an arrested run and
//     over [flow_window_from * t_end, t_end] otherwise, in `blocks` blocks.
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "engine/internal/binary_io_fwd.h"
#include "engine/observables.h"
#include "engine/outcome.h"
#include "engine/run_config.h"
#include "engine/steady_state.h"

namespace flowarrest {

// Why the dynamics of a sample cannot go on (non-finite values, a collapsed cell), or nothing.
std::optional<std::string> dynamics_failure(const Sample& s);

struct Judgement {
  Outcome outcome = Outcome::kUndecided;
  double arrest_time = -1;  // simulation units; -1 unless arrested
  SteadyState steady;       // means over the arrested plateau or the flowing window
};

class RunJudge {
 public:
  // The criteria, window and pressure of a stress-controlled config; throws
  // std::invalid_argument for another protocol, which has no outcome.
  explicit RunJudge(const RunConfig& config);

  void add(const Sample& s);
  // The applied pressure the inertial number is judged at from the next sample on (a staged
  // run's changes by stage).
  void set_applied_pressure(double pressure) { pressure_ = pressure; }
  bool arrest_confirmed() const { return detector_.arrest_confirmed(); }
  // Whether the samples so far already show a steady flow, as the verdict at the end would.
  bool flowing_steadily() const { return detector_.classify() == Outcome::kFlow; }
  // Whether the run should end now: arrest confirmed and outcome.stop_at_arrest set.
  bool stop_early() const { return arrest_confirmed() && stop_at_arrest_; }
  // The verdict on the run that ended at t_end (the last sample's time, also when that
  // sample failed); `failed` when the dynamics failed.
  Judgement judge(double t_end, bool failed) const;
  double collision_time() const { return tc_; }

  void save(engine::internal::BinaryWriter& w) const;
  void restore(engine::internal::BinaryReader& r);

 private:
  double tc_;
  double pressure_;
  double flow_window_from_;
  int blocks_;
  bool stop_at_arrest_;
  OutcomeDetector detector_;
  SteadyStateRecorder steady_;
};

// {"outcome", "t_arrest_tc" (null unless arrested), "steady_state": {"window_tc", "samples",
// "blocks", "means": {name: {"mean", "error"}}}}, times in collision times tc: the keys a
// run's summary.json carries.
nlohmann::json judgement_json(const Judgement& j, double tc);

}  // namespace flowarrest
