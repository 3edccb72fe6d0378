#pragma once
// Critical values of each flow-arrest boundary from a campaign's state points
// (docs/critical-values.md, section 2). Pure functions: the caller reads the state points from the store and
// writes the records back.
//
// Per boundary (mu_s, pressure, n), estimate_critical_values emits these records, in this order:
//   state_points   how many state points entered the estimate (outcome arrest, flow or mixed);
//                  the note counts pending points and points whose runs all failed, which are
//                  left out
//   runs           how many done runs those state points hold
//   mu_c, phi_c, Z_c, ac_c
//                  bracketed by the arrested state point with the largest measured mu and the
//                  flowing state point with the smallest measured mu: value = midpoint of the two
//                  means, error = sqrt((half difference)^2 + (se_a^2 + se_f^2) / 4). Mixed state
//                  points never form a side; the note counts them. When a side is missing the
//                  value is empty: mu_c gets bound "> x" (only arrested, x = largest arrested mu)
//                  or "< x" (only flowing, x = smallest flowing mu); phi_c, Z_c and ac_c get
//                  "unbracketed (no flowing state point)" and the like, because arrested states
//                  have nearly mu-independent phi and Z (the paper's Figs. 2b, 4a) and so give no
//                  inequality for them; the note then gives the one side's value.
//   phi_J, Z_J     the arrested tau_a = 0 state point's mean and standard error
//   bracket_low, bracket_high
//                  the applied stress ratios of the arrested and the flowing bracketing point,
//                  each present whenever its side exists
//   bracket_width  flowing mu - arrested mu (measured), error sqrt(se_a^2 + se_f^2)
//   mu_c_fit, t_arrest_exponent, t_arrest_amplitude
//                  fit_arrest_time_divergence over the boundary's arrested state points
//                  (<t_arrest> = amplitude (mu_c_fit - tau_a/p_a)^-exponent; the amplitude's
//                  error is not estimated)
// An absent value always comes with a non-empty bound saying why.
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"

namespace flowarrest::analysis {

std::vector<db::CriticalValueRecord> estimate_critical_values(const std::vector<db::StatePoint>& points);

struct ArrestTimeDivergence {
  double mu_c = 0, mu_c_error = 0;
  double beta = 0, beta_error = 0;
  double amplitude = 0;
  int points = 0;
  int degrees_of_freedom = 0;  // points - 3; with none left the errors are not estimated (0)
};

struct ArrestTimeDivergenceFit {
  std::optional<ArrestTimeDivergence> fit;
  std::string why_not;  // set when fit is empty
};

// Least-squares fit of log <t_arrest> = log A - beta log(mu_c - r) over applied stress ratios
// r > 0 (the points with r <= 0 or a non-positive time are ignored). mu_c is searched on a
// log-spaced grid mu_c = max(r) + span 10^k, k in [-4, 1], span = max(r) - min(r), then refined
// by golden section. The error of mu_c is half the width of the profile interval where the
// residual stays below min_residual (1 + 1/dof), the Delta chi^2 = 1 interval when the noise
// variance is estimated as min_residual / dof; it handles the asymmetric profile near the
// divergence better than the curvature would. Refused with fewer than 3 distinct r, with the
// best mu_c at an edge of the search range, or with beta <= 0.
ArrestTimeDivergenceFit fit_arrest_time_divergence(const std::vector<double>& stress_ratios,
                                                   const std::vector<double>& mean_arrest_times);

}  // namespace flowarrest::analysis
