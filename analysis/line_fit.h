#pragma once
// Ordinary least-squares lines and power laws: the fits behind the reports' scaling laws
// (mu - mu_c ~ I^alpha and the like) and the campaign's arrest-time divergence fit.
#include <optional>
#include <string>
#include <vector>

namespace flowarrest::analysis {

struct LineFit {
  double intercept = 0, slope = 0;
  double residual = 0;          // sum of squared residuals
  double x_sum_of_squares = 0;  // sum (x - mean x)^2
  double x_mean = 0;
  int points = 0;
  // The slope's standard error with the noise variance estimated from the residual
  // (residual / (points - 2)); 0 when no degree of freedom is left.
  double slope_error() const;
  // The intercept's, likewise: sigma sqrt(1/n + mean x^2 / Sxx).
  double intercept_error() const;
};

// y = intercept + slope x. Throws std::invalid_argument unless xs and ys have the same size
// and hold at least two distinct x.
LineFit fit_line(const std::vector<double>& xs, const std::vector<double>& ys);

struct PowerLaw {
  double amplitude = 0, exponent = 0, exponent_error = 0;  // y = amplitude x^exponent
  int points = 0;  // with 2 the exponent's error is not estimated (0)
};

struct PowerLawFit {
  std::optional<PowerLaw> fit;
  std::string why_not;  // set when fit is empty
};

// The least-squares line through (log x, log y) over the points with x > 0 and y > 0 (finite);
// refused, with the reason, with fewer than two such points at distinct x.
PowerLawFit fit_power_law(const std::vector<double>& xs, const std::vector<double>& ys);

}  // namespace flowarrest::analysis
