#pragma once
// Adaptive refinement of a flow-arrest boundary: after the initial grid, new state points go
// inside the bracket in applied stress ratio until it is narrower than a tolerance or the
// point budget is spent. One point at a time: the next choice depends on its outcome.
#include <vector>

#include "db/store.h"

namespace flowarrest::campaign {

struct RefinementSettings {
  double tolerance = 0.02;  // on the applied tau_a/p_a bracket
  int seeds = 2;            // seeds per new state point (used by the campaign, not here)
  int max_points = 6;       // new state points per boundary
};

// For the state points of one boundary (mu_s, pressure, n). Proposes nothing while any point is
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
