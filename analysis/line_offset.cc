#include "analysis/line_offset.h"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <fmt/format.h>

namespace flowarrest::analysis {

LineOffsetResult offset_from_line(const LineFit& reference, const std::vector<double>& xs, const std::vector<double>& ys) {
  if (xs.size() != ys.size()) return {std::nullopt, "as many x as y needed"};
  if (xs.size() < 2) return {std::nullopt, fmt::format("{} point(s): at least two needed for their scatter", xs.size())};
  if (reference.points < 3) {
    return {std::nullopt, fmt::format("the reference line has {} point(s): at least three needed", reference.points)};
  }
  const double n = static_cast<double>(xs.size());
  double mean_x = 0, mean_r = 0;
  std::vector<double> residuals(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    residuals[i] = ys[i] - reference.intercept - reference.slope * xs[i];
    mean_x += xs[i] / n;
    mean_r += residuals[i] / n;
  }
  double scatter = 0;
  for (const double r : residuals) scatter += (r - mean_r) * (r - mean_r);
  const double own = scatter / (n - 1) / n;
  const double reference_dof = reference.points - 2;
  const double sigma2 = reference.residual / reference_dof;
  const double dx = mean_x - reference.x_mean;
  const double line = sigma2 * (1.0 / reference.points + dx * dx / reference.x_sum_of_squares);
  LineOffset o;
  o.points = static_cast<int>(xs.size());
  o.offset = mean_r;
  o.error = std::sqrt(own + line);
  const double denominator = own * own / (n - 1) + line * line / reference_dof;
  o.degrees_of_freedom = denominator > 0 ? (own + line) * (own + line) / denominator : n - 1;
  const double t = boost::math::quantile(boost::math::students_t(o.degrees_of_freedom), 0.975);
  o.low95 = o.offset - t * o.error;
  o.high95 = o.offset + t * o.error;
  return {o, ""};
}

}  // namespace flowarrest::analysis
