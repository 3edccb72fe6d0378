#pragma once
// The outcome model of a flow-arrest boundary: over every run, not over state-point means,
// the probability that a run arrests within its budget t_max at the stress ratio
// x = tau_a/p_a is a probit,
//     P(arrest | x) = Phi((x_c - x) / s),
// fitted by maximum likelihood with Firth's (1993) penalty, half the log-determinant of the
// Fisher information: it removes the estimate's small-sample bias and keeps the slope 1/s
// finite when every arrest lies below every flow (separation). x_c is the 50% point, s the
// transition's width. Intervals on x_c are profile penalised-likelihood intervals (Heinze &
// Schemper 2002): the x_c whose profile lies within chi^2_1(level)/2 of its maximum. Under
// separation the estimate says so, x_c is the bracket's midpoint, and the intervals hold at
// least the bracket: never a spuriously narrow one. See docs/critical-values.md.
#include <span>
#include <string>
#include <vector>

#include "analysis/interval.h"

namespace flowarrest::analysis {

// One run: its stress ratio and whether it arrested within t_max.
struct BinaryOutcome {
  double x = 0;
  bool arrested = false;
};

enum class ThresholdFit {
  kEstimated,   // an interior maximum: x_c, s and profile-likelihood intervals
  kSeparated,   // no arrest above a flow: no finite slope without the penalty; x_c is the
                // bracket's midpoint and the intervals hold the bracket
  kOneSided,    // only arrests, or only flows: x_c is a bound (see bound)
  kNoTrend,     // arrests do not lie below flows at all: the model does not describe the data
  kTooFewRuns,  // fewer than two distinct stress ratios
};
std::string to_string(ThresholdFit fit);

struct ThresholdEstimate {
  ThresholdFit fit = ThresholdFit::kTooFewRuns;
  double x_c = kNaN;    // kEstimated, kSeparated
  double width = kNaN;  // s, kEstimated only
  Interval interval68, interval95;                           // kEstimated, kSeparated
  std::string bound;  // kOneSided: "> X" (every run arrested up to X) or "< X"
  int runs = 0;
  bool has_value() const { return fit == ThresholdFit::kEstimated || fit == ThresholdFit::kSeparated; }
};

// Fits the model to the runs of one boundary.
ThresholdEstimate fit_outcome_model(std::span<const BinaryOutcome> runs);

// The profile penalised log-likelihood of x_c: maximised over the width at fixed x_c. Exposed for tests and figures.
double profile_log_likelihood(std::span<const BinaryOutcome> runs, double x_c);

}  // namespace flowarrest::analysis
