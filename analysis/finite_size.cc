#include "analysis/finite_size.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>

namespace flowarrest::analysis {

const char* to_string(SizeFit fit) {
  switch (fit) {
    case SizeFit::kEstimated: return "estimated";
    case SizeFit::kTooFewSizes: return "too few sizes";
  }
  return "?";
}

namespace {

constexpr int kBits = 40;           // Brent's and TOMS 748's tolerance, in bits
constexpr int kExponentGrid = 160;  // log-spaced exponents searched before Brent refines

// Weighted sums over the points of u = N^-g and the residual r = y - y_inf (or y).
struct Sums {
  double w = 0, wu = 0, wuu = 0, wr = 0, wur = 0, wrr = 0;
};

Sums sums_at(std::span<const SizePoint> points, double g, double limit) {
  Sums s;
  for (const SizePoint& p : points) {
    const double w = 1 / (p.error * p.error), u = std::pow(p.n, -g), r = p.value - limit;
    s.w += w, s.wu += w * u, s.wuu += w * u * u, s.wr += w * r, s.wur += w * u * r, s.wrr += w * r * r;
  }
  return s;
}

// The weighted least squares at a fixed g: (y_inf, a) free, or y_inf held at `limit`.
struct LinearFit {
  double limit, amplitude, chi_squared;
};

LinearFit both_free(std::span<const SizePoint> points, double g) {
  const Sums s = sums_at(points, g, 0);
  const double det = s.w * s.wuu - s.wu * s.wu;
  const double a = (s.w * s.wur - s.wu * s.wr) / det;
  const double limit = (s.wr - a * s.wu) / s.w;
  return {limit, a, sums_at(points, g, limit).wrr - a * a * s.wuu};
}

LinearFit limit_held(std::span<const SizePoint> points, double g, double limit) {
  const Sums s = sums_at(points, g, limit);
  const double a = s.wur / s.wuu;
  return {limit, a, s.wrr - a * s.wur};
}

// The exponent and fit that minimise fit_at(g)'s chi^2 over the settings' range.
template <class FitAt>
std::pair<double, LinearFit> best_exponent(const FiniteSizeSettings& settings, FitAt fit_at) {
  if (settings.exponent) return {*settings.exponent, fit_at(*settings.exponent)};
  const double lo = std::log(settings.min_exponent), hi = std::log(settings.max_exponent);
  const double h = (hi - lo) / kExponentGrid;
  int best = 0;
  double best_chi = INFINITY;
  for (int k = 0; k <= kExponentGrid; ++k) {
    const double chi = fit_at(std::exp(lo + k * h)).chi_squared;
    if (chi < best_chi) best_chi = chi, best = k;
  }
  std::uintmax_t iterations = 100;
  const auto [log_g, chi] = boost::math::tools::brent_find_minima(
      [&](double v) { return fit_at(std::exp(v)).chi_squared; }, lo + std::max(0, best - 1) * h,
      lo + std::min(kExponentGrid, best + 1) * h, kBits, iterations);
  const double g = chi <= best_chi ? std::exp(log_g) : std::exp(lo + best * h);
  return {g, fit_at(g)};
}

void check(std::span<const SizePoint> points, const FiniteSizeSettings& settings) {
  for (const SizePoint& p : points) {
    if (!(p.n > 0) || !std::isfinite(p.n) || !std::isfinite(p.value) || !(p.error > 0) || !std::isfinite(p.error)) {
      throw std::invalid_argument("finite-size fit: a point needs N > 0, a finite value and a positive finite error");
    }
  }
  const bool range_ok = settings.exponent ? *settings.exponent > 0 && std::isfinite(*settings.exponent)
                                          : settings.min_exponent > 0 && settings.max_exponent > settings.min_exponent &&
                                                std::isfinite(settings.max_exponent);
  if (!range_ok) throw std::invalid_argument("finite-size fit: the exponent must be positive (its range not empty)");
}

// The profile at a fixed y_inf, on points already checked.
double profile_at(std::span<const SizePoint> points, double limit, const FiniteSizeSettings& settings) {
  return best_exponent(settings, [&](double g) { return limit_held(points, g, limit); }).second.chi_squared;
}

// Where the profile rises above `target` walking from the estimate in steps that grow by 1.5
// up to a million of the points' largest error; +-inf when it never does (the data do not
// bound that side).
double crossing(std::span<const SizePoint> points, const FiniteSizeSettings& settings, double estimate,
                double target, int direction) {
  double scale = 0;
  for (const SizePoint& p : points) scale = std::max(scale, p.error);
  auto excess = [&](double y) { return profile_at(points, y, settings) - target; };
  double inside = estimate;
  for (double step = scale / 8; step < 1e6 * scale; step *= 1.5) {
    const double y = inside + direction * step;
    if (excess(y) > 0) {
      std::uintmax_t iterations = 100;
      const auto [a, b] = boost::math::tools::toms748_solve(excess, std::min(inside, y), std::max(inside, y),
                                                            boost::math::tools::eps_tolerance<double>(kBits), iterations);
      return (a + b) / 2;
    }
    inside = y;
  }
  return direction * INFINITY;
}

Interval interval_at(std::span<const SizePoint> points, const FiniteSizeSettings& settings,
                     const FiniteSizeEstimate& e, double level) {
  const double target = e.chi_squared + boost::math::quantile(boost::math::chi_squared(1), level);
  return {crossing(points, settings, e.limit, target, -1), crossing(points, settings, e.limit, target, +1)};
}

}  // namespace

double finite_size_profile(std::span<const SizePoint> points, double limit, const FiniteSizeSettings& settings) {
  check(points, settings);
  return profile_at(points, limit, settings);
}

FiniteSizeEstimate fit_finite_size(std::span<const SizePoint> points, const FiniteSizeSettings& settings) {
  check(points, settings);
  std::set<double> sizes;
  for (const SizePoint& p : points) sizes.insert(p.n);
  FiniteSizeEstimate e;
  e.sizes = static_cast<int>(sizes.size());
  e.exponent_fixed = settings.exponent.has_value();
  const int parameters = e.exponent_fixed ? 2 : 3;
  if (e.sizes < parameters) return e;
  const auto [g, fit] = best_exponent(settings, [&](double x) { return both_free(points, x); });
  e.fit = SizeFit::kEstimated;
  e.limit = fit.limit, e.amplitude = fit.amplitude, e.exponent = g;
  e.chi_squared = std::max(0.0, fit.chi_squared);
  e.degrees_of_freedom = static_cast<int>(points.size()) - parameters;
  e.interval68 = interval_at(points, settings, e, 0.6826894921370859);
  e.interval95 = interval_at(points, settings, e, 0.95);
  return e;
}

}  // namespace flowarrest::analysis
