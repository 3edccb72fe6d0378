#pragma once
// The model estimates of a campaign's boundaries, from its individual done runs, as records
// for the store beside the bracket's: per boundary (mu_s, p_a, N),
//   method outcome_model (analysis/outcome_model.h): x_c, the 50% point of P(arrest within
//     t_max | tau_a/p_a), with its width s, and mu_c, phi_c, Z_c and ac_c at x_c
//     (analysis/critical_point.h);
//   method arrest_time (analysis/arrest_time_model.h): x_c, the divergence point of the arrest
//     time, with beta, sigma and log_A (t in t_c), and mu_c at x_c.
// A record's value is empty when the model gives none, and its bound says why. Its error is
// the 68% interval's half-width; low68/high68 and low95/high95 are the intervals. The note
// counts the runs; the settings record the choices (as JSON).
//
// Undecided runs (still creeping at t_max, neither arrested nor steadily flowing) did not
// arrest within t_max: by default they count as flows, which is what the outcome model
// measures, and enter the arrest-time model censored at t_max. The outcome model's note says
// how far x_c moves when they count as arrests instead.
#include <vector>

#include "db/records.h"

namespace flowarrest::analysis {

enum class UndecidedAs { kFlow, kArrest };

std::vector<db::CriticalValueRecord> estimate_with_models(const std::vector<db::BoundaryRunRecord>& runs,
                                                          UndecidedAs undecided = UndecidedAs::kFlow);

}  // namespace flowarrest::analysis
