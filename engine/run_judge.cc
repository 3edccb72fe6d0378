#include "engine/run_judge.h"

#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "engine/internal/binary_io.h"

namespace flowarrest {

using nlohmann::json;

namespace {

const StressControlled& stress_protocol(const RunConfig& config) {
  const auto* stress = std::get_if<StressControlled>(&config.protocol);
  if (stress == nullptr) {
    throw std::invalid_argument(fmt::format("RunJudge: a '{}' run has no outcome (only 'stress')",
                                            protocol_name(config.protocol)));
  }
  return *stress;
}

}  // namespace

std::optional<std::string> dynamics_failure(const Sample& s) {
  const double probe = s.kinetic_translational + s.kinetic_rotational + s.pressure + s.xy +
                       s.volume + s.strain_rate;
  if (!std::isfinite(probe)) return "the dynamics diverged (non-finite energy, stress or cell)";
  if (s.phi >= 1) return fmt::format("the cell collapsed (phi = {:.4g})", s.phi);
  return std::nullopt;
}

RunJudge::RunJudge(const RunConfig& config)
    : tc_(flowarrest::collision_time(config.contact)),
      pressure_(stress_protocol(config).pressure),
      flow_window_from_(config.flow_window_from),
      blocks_(config.blocks),
      stop_at_arrest_(config.outcome.stop_at_arrest),
      detector_(config.outcome, tc_) {}

// The detector judges the strain rate at the applied pressure, not at the measured one: the
// applied pressure is what the arrest threshold is stated against, and it does not fluctuate.
void RunJudge::add(const Sample& s) {
  detector_.add(s.time, inertial_number(s.strain_rate, pressure_));
  steady_.add(s);
}

Judgement RunJudge::judge(double t_end, bool failed) const {
  Judgement j;
  j.outcome = failed ? Outcome::kFailed : detector_.classify();
  double from = flow_window_from_ * t_end;
  if (j.outcome == Outcome::kArrest) {
    j.arrest_time = detector_.arrest_time();
    from = j.arrest_time;
  }
  j.steady = steady_.average(from, t_end, blocks_);
  return j;
}

// The detector, then the steady recorder: the layout checkpoints have always had.
void RunJudge::save(engine::internal::BinaryWriter& w) const {
  detector_.save(w);
  steady_.save(w);
}

void RunJudge::restore(engine::internal::BinaryReader& r) {
  detector_.restore(r);
  steady_.restore(r);
}

json judgement_json(const Judgement& j, double tc) {
  json means;
  for (std::size_t k = 0; k < kSteadyObservables.size(); ++k) {
    means[kSteadyObservables[k]] = {{"mean", j.steady.values[k].mean},
                                    {"error", j.steady.values[k].error}};
  }
  return {{"outcome", to_string(j.outcome)},
          {"t_arrest_tc", j.arrest_time >= 0 ? json(j.arrest_time / tc) : json(nullptr)},
          {"steady_state",
           {{"window_tc", {j.steady.t_from / tc, j.steady.t_to / tc}},
            {"samples", j.steady.samples},
            {"blocks", j.steady.blocks},
            {"means", means}}}};
}

}  // namespace flowarrest
