#include "analysis/line_fit.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <set>
#include <stdexcept>

namespace flowarrest::analysis {

double LineFit::slope_error() const {
  if (points <= 2) return 0;
  return std::sqrt(residual / (points - 2) / x_sum_of_squares);
}

double LineFit::intercept_error() const {
  if (points <= 2) return 0;
  return std::sqrt(residual / (points - 2) * (1.0 / points + x_mean * x_mean / x_sum_of_squares));
}

LineFit fit_line(const std::vector<double>& xs, const std::vector<double>& ys) {
  if (xs.size() != ys.size()) throw std::invalid_argument("fit_line: as many x as y needed");
  // Without building a set: the arrest-time fit calls this some 10^3 times a boundary.
  if (std::all_of(xs.begin(), xs.end(), [&](double x) { return x == xs.front(); })) {
    throw std::invalid_argument("fit_line: at least two distinct x needed");
  }
  const double n = static_cast<double>(xs.size());
  double x_mean = 0, y_mean = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    x_mean += xs[i] / n;
    y_mean += ys[i] / n;
  }
  LineFit line;
  line.points = static_cast<int>(xs.size());
  line.x_mean = x_mean;
  double xy = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    line.x_sum_of_squares += (xs[i] - x_mean) * (xs[i] - x_mean);
    xy += (xs[i] - x_mean) * (ys[i] - y_mean);
  }
  line.slope = xy / line.x_sum_of_squares;
  line.intercept = y_mean - line.slope * x_mean;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double r = ys[i] - line.intercept - line.slope * xs[i];
    line.residual += r * r;
  }
  return line;
}

PowerLawFit fit_power_law(const std::vector<double>& xs, const std::vector<double>& ys) {
  if (xs.size() != ys.size()) throw std::invalid_argument("fit_power_law: as many x as y needed");
  std::vector<double> log_x, log_y;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (xs[i] > 0 && ys[i] > 0 && std::isfinite(xs[i]) && std::isfinite(ys[i])) {
      log_x.push_back(std::log(xs[i]));
      log_y.push_back(std::log(ys[i]));
    }
  }
  const std::size_t distinct = std::set<double>(log_x.begin(), log_x.end()).size();
  if (distinct < 2) {
    return {.fit = std::nullopt,
            .why_not = fmt::format("needs two points with positive values at distinct x (has {})", distinct)};
  }
  const LineFit line = fit_line(log_x, log_y);
  return {.fit = PowerLaw{.amplitude = std::exp(line.intercept),
                          .exponent = line.slope,
                          .exponent_error = line.slope_error(),
                          .points = line.points},
          .why_not = ""};
}

}  // namespace flowarrest::analysis
