#pragma once
// The finite-size extrapolation of a critical value measured at several system sizes N:
//     y(N) = y_inf + a N^(-g),
// fitted by weighted least squares to the values with their standard errors (which makes the
// sum of squares a chi^2 and the fit a maximum-likelihood fit for normal errors). For a fixed
// exponent g the model is linear in (y_inf, a), so g is profiled on its own; the interval on
// y_inf is a profile-likelihood interval, the y_inf at which the chi^2 minimised over (a, g)
// rises by the level's chi^2_1 quantile (3.84 at 95%). See docs/critical-values.md, section 8.
#include <optional>
#include <span>

#include "analysis/interval.h"

namespace flowarrest::analysis {

// One size's value: N, the estimate and its standard error (> 0).
struct SizePoint {
  double n = 0;
  double value = 0;
  double error = 0;
};

struct FiniteSizeSettings {
  // Fixed exponent; empty: fitted within [min_exponent, max_exponent]. A free exponent near
  // zero trades y_inf against a without bound (a N^-g ~ a - a g log N), so the range is part
  // of the model and is reported with the estimate.
  std::optional<double> exponent;
  double min_exponent = 0.1, max_exponent = 3.0;
};

enum class SizeFit {
  kEstimated,
  kTooFewSizes,  // fewer distinct N than parameters (three with a free exponent, two fixed)
};
const char* to_string(SizeFit fit);

struct FiniteSizeEstimate {
  SizeFit fit = SizeFit::kTooFewSizes;
  double limit = kNaN, amplitude = kNaN, exponent = kNaN;  // y_inf, a, g
  double chi_squared = kNaN;
  int sizes = 0, degrees_of_freedom = 0;
  bool exponent_fixed = false;
  // Profile-likelihood intervals on y_inf; an end the data do not bound is -inf/+inf.
  Interval interval68, interval95;
  bool has_value() const { return fit == SizeFit::kEstimated; }
};

// Throws std::invalid_argument for a point with N <= 0, a non-finite value or an error that
// is not positive and finite, or for settings with an empty or non-positive exponent range.
FiniteSizeEstimate fit_finite_size(std::span<const SizePoint> points, const FiniteSizeSettings& settings = {});

// The chi^2 at a fixed y_inf, minimised over a (and g when it is free). Exposed for tests.
double finite_size_profile(std::span<const SizePoint> points, double limit, const FiniteSizeSettings& settings = {});

}  // namespace flowarrest::analysis
