#pragma once
// The censored arrest-time model of a flow-arrest boundary: below the divergence point x_c a
// run arrests after a time that diverges as a power law with log-normal scatter,
//     log t_arrest = log A - beta log(x_c - x) + e,   e ~ Normal(0, sigma^2),
// and at x >= x_c it never arrests. A run that flowed to its t_max says only that its arrest
// time exceeds t_max: it enters right-censored, with the survival probability
// P(t_arrest > t_max), which is 1 at x >= x_c. Maximum likelihood over (A, beta, x_c, sigma)
// over the individual runs; for fixed x_c the rest is a censored linear regression in
// log(x_c - x) (the Tobit model, Tobin 1958), concave in Olsen's (1978) parameters, so x_c is
// profiled and its intervals are profile-likelihood intervals. See docs/critical-values.md.
#include <span>

#include "analysis/interval.h"

namespace flowarrest::analysis {

// One run: its stress ratio, whether it arrested, and its arrest time or, for a run that
// flowed, the time it ran to (its t_max), in any unit shared by the runs.
struct TimedOutcome {
  double x = 0;
  bool arrested = false;
  double time = 0;
};

enum class DivergenceFit {
  kEstimated,      // an interior maximum in x_c with beta > 0
  kTooFewArrests,  // fewer than five arrests, or fewer than three distinct stress ratios among them
  kNoDivergence,   // the best fit's arrest time does not grow towards x_c (beta <= 0)
};
const char* to_string(DivergenceFit fit);

struct DivergenceEstimate {
  DivergenceFit fit = DivergenceFit::kTooFewArrests;
  double x_c = kNaN, log_A = kNaN, beta = kNaN, sigma = kNaN;
  // x_c > every arrested run's x by the model, so an interval's low end is at least that x;
  // a high end the data do not bound is +inf.
  Interval interval68, interval95;
  int runs = 0, arrests = 0, censored = 0;  // censored: flowed at x below the estimate's x_c
  bool has_value() const { return fit == DivergenceFit::kEstimated; }
};

DivergenceEstimate fit_arrest_time_model(std::span<const TimedOutcome> runs);

// The profile log-likelihood of x_c (maximised over A, beta and sigma); -inf where an
// arrested run lies at or above x_c. Exposed for tests and figures.
double arrest_time_profile(std::span<const TimedOutcome> runs, double x_c);

// How far the profile falls below its maximum at the ends of the interval of confidence
// `level`, with `observations` runs below x_c: n log(1 + F / (n - 3)) / 2, F the level's
// quantile of F(1, n - 3), exact for a normal regression with three parameters in its mean
// (Bates & Watts 1988, section 6.1), and chi^2_1(level) / 2 as n grows.
double arrest_time_profile_drop(int observations, double level);

}  // namespace flowarrest::analysis
