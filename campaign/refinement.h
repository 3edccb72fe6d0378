#pragma once
// Adaptive refinement of a flow-arrest boundary: after the initial grid, new state points (a
// group of seeds each) until the boundary is known to a tolerance or the point budget is spent.
// One point at a time: the next choice depends on its outcome. Two designs
// (docs/critical-values.md):
// - bisection: the midpoint of the bracket in applied stress ratio, until the bracket is at
//   most `tolerance` wide;
// - likelihood: where the next seeds most narrow the outcome model's 95% interval on x_c
//   (analysis/design.h), until its half-width is at most `tolerance`; it may add seeds to a
//   point that holds runs already. It weighs each candidate by what its runs are expected to
//   cost: an arrested run costs the mean duration of the arrests at the boundary's highest
//   arrested stress ratio (those nearest it) over the mean flowing (or undecided) duration,
//   clamped to [0.05, 1], 1 until both sides have durations (DesignSettings::arrest_cost).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/store.h"

namespace flowarrest::campaign {

enum class RefinementDesign { kBisection, kLikelihood };
std::string to_string(RefinementDesign design);  // "bisection" | "likelihood"
std::optional<RefinementDesign> parse_refinement_design(std::string_view name);

struct RefinementSettings {
  RefinementDesign design = RefinementDesign::kBisection;
  double tolerance = 0.02;  // bisection: the bracket's width; likelihood: the 95% half-width on x_c
  int seeds = 2;            // seeds per new state point
  int max_points = 6;       // new state points (groups of seeds) per boundary
};

// A state point to add, and what the design saw when it chose it (recorded in the store).
struct StatePointChoice {
  double stress_ratio = 0;
  std::string reason;
};

// The next state point of one boundary, by the settings' design. group_points: the boundary's
// state points; group_runs: its done runs that did not fail (undecided runs count as flows, as
// in the outcome model); points_already_added: groups of seeds refinement added so far.
// Nothing while any point is pending, once the tolerance or max_points is reached, or when the
// design has nothing useful to add.
std::optional<StatePointChoice> choose_state_point(const std::vector<db::StatePoint>& group_points,
                                                   const std::vector<db::BoundaryRunRecord>& group_runs,
                                                   const RefinementSettings& settings, int points_already_added);

// Bisection, for the state points of one boundary (mu_s, pressure, n). Proposes nothing while any point is
// pending, without both an arrested and a flowing point, when the bracket is at most the
// tolerance wide, or when points_already_added reached max_points. The bracket runs from the
// largest applied ratio of an arrested point below the smallest flowing one, to that flowing
// one. The proposal is its midpoint, rounded to 1e-6 so that run identities built from it are
// stable. Mixed points never become sides, so one may already sit there; then the proposal is
// the middle of the widest part of the bracket free of existing points, and nothing when that
// part is no wider than the tolerance. At most one ratio is returned.
std::vector<double> next_stress_ratios(const std::vector<db::StatePoint>& group_points,
                                       const RefinementSettings& settings, int points_already_added);

}  // namespace flowarrest::campaign
