#pragma once
// The outcome and steady-state lines `flowarrest run` prints after a stress-controlled run,
// shared by `flowarrest analyze-lammps` so that the two read alike:
//   outcome: arrest at t = 812.5 t_c
//     steady state over t = 812.5 .. 1012.5 t_c (21 samples, 10 blocks):
//       phi  = 0.5912 +- 0.00012
//       ...
#include <string>
#include <vector>

#include "engine/run_judge.h"

namespace flowarrest::cli {

// The steady-state observables printed, in order.
std::vector<std::string> printed_observables();

// One line for the outcome, one for the window, one for each of `observables`; tc converts
// times to collision times.
std::string judgement_text(const Judgement& j, double tc,
                           const std::vector<std::string>& observables = printed_observables());

}  // namespace flowarrest::cli
