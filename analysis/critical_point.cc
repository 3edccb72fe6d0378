#include "analysis/critical_point.h"

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

namespace flowarrest::analysis {
namespace {

constexpr double kOneSigma = 0.6826894921370859;

// The two distinct stress ratios nearest x_c on each side (at most four), whose runs the line
// of mu against x is fitted over: near enough that mu(x) is straight, enough for a slope.
std::set<double> nearest_ratios(std::span<const RunObservables> runs, double x_c) {
  std::set<double> below, above;
  for (const RunObservables& r : runs) {
    if (std::isnan(r.mu)) continue;
    (r.x <= x_c ? below : above).insert(r.x);
  }
  std::set<double> chosen;
  for (auto it = below.rbegin(); it != below.rend() && chosen.size() < 2; ++it) chosen.insert(*it);
  const std::size_t from_below = chosen.size();
  for (auto it = above.begin(); it != above.end() && chosen.size() < from_below + 2; ++it) chosen.insert(*it);
  return chosen;
}

// Least squares of mu against x, with the standard error of its prediction at any x.
struct Line {
  double n = 0, mean_x = 0, mean_mu = 0, sxx = 0, slope = 0, residual_var = 0;
  double at(double x) const { return mean_mu + slope * (x - mean_x); }
  double se_at(double x) const { return std::sqrt(residual_var * (1 / n + (x - mean_x) * (x - mean_x) / sxx)); }
};

Line fit_line(std::span<const RunObservables> runs, const std::set<double>& ratios) {
  Line l;
  auto used = [&](const RunObservables& r) { return !std::isnan(r.mu) && ratios.count(r.x) > 0; };
  for (const RunObservables& r : runs) {
    if (used(r)) l.n += 1, l.mean_x += r.x, l.mean_mu += r.mu;
  }
  l.mean_x /= l.n, l.mean_mu /= l.n;
  double sxy = 0;
  for (const RunObservables& r : runs) {
    if (used(r)) l.sxx += (r.x - l.mean_x) * (r.x - l.mean_x), sxy += (r.x - l.mean_x) * (r.mu - l.mean_mu);
  }
  l.slope = sxy / l.sxx;
  double ss = 0;
  for (const RunObservables& r : runs) {
    if (used(r)) ss += std::pow(r.mu - l.at(r.x), 2);
  }
  // Two runs at two ratios fit exactly and leave the scatter unknown: zero.
  l.residual_var = l.n > 2 ? ss / (l.n - 2) : 0;
  return l;
}

double quantile_of(double level) { return boost::math::quantile(boost::math::normal(), 0.5 + level / 2); }

// x_c's interval carried through the line, widened at each end by the line's own error there.
// An unbounded end stays unbounded: a straight line is no guide that far out.
Interval mapped(const Interval& x, const Line& line, double z) {
  const double low = std::isfinite(x.low) ? line.at(x.low) : (line.slope >= 0 ? x.low : -x.low);
  const double high = std::isfinite(x.high) ? line.at(x.high) : (line.slope >= 0 ? x.high : -x.high);
  const double err_low = std::isfinite(x.low) ? z * line.se_at(x.low) : 0;
  const double err_high = std::isfinite(x.high) ? z * line.se_at(x.high) : 0;
  return {std::min(low - err_low, high - err_high), std::max(low + err_low, high + err_high)};
}

double observable(const RunObservables& r, Observable which) {
  switch (which) {
    case Observable::kPhi: return r.phi;
    case Observable::kZ: return r.Z;
    case Observable::kAc: return r.ac;
  }
  return kNaN;
}

// The runs of one side: those of the given outcome at the stress ratio nearest x_c that has any.
std::vector<double> side_values(std::span<const RunObservables> runs, double x_c, bool arrested, Observable which) {
  double nearest = kNaN;
  for (const RunObservables& r : runs) {
    if (r.arrested != arrested || std::isnan(observable(r, which))) continue;
    if (std::isnan(nearest) || std::fabs(r.x - x_c) < std::fabs(nearest - x_c)) nearest = r.x;
  }
  std::vector<double> values;
  for (const RunObservables& r : runs) {
    if (r.arrested == arrested && r.x == nearest && !std::isnan(observable(r, which))) values.push_back(observable(r, which));
  }
  return values;
}

double mean_of(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

struct SideStats {
  double n = 0, mean = 0, var = kNaN;  // var: the sample variance, NaN with one run
};

SideStats stats_of(const std::vector<double>& v) {
  SideStats s;
  s.n = static_cast<double>(v.size());
  s.mean = mean_of(v);
  if (v.size() > 1) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.var = ss / (s.n - 1);
  }
  return s;
}

// Welch's interval for the midpoint of two means: (m_a + m_f)/2 +- t se, with
// se^2 = (s_a^2/n_a + s_f^2/n_f)/4 and Welch-Satterthwaite's degrees of freedom. A side of one
// run borrows the other side's variance (and its degrees of freedom); with one run a side on
// both, nothing bounds the interval.
Interval welch_interval(const SideStats& a, const SideStats& f, double level) {
  const bool va = !std::isnan(a.var), vf = !std::isnan(f.var);
  if (!va && !vf) return {};
  const double var_a = va ? a.var : f.var, var_f = vf ? f.var : a.var;
  const double ta = var_a / a.n, tf = var_f / f.n;
  const double se = 0.5 * std::sqrt(ta + tf);
  const double mid = (a.mean + f.mean) / 2;
  if (se == 0) return {mid, mid};
  double dof;
  if (va && vf) dof = (ta + tf) * (ta + tf) / (ta * ta / (a.n - 1) + tf * tf / (f.n - 1));
  else dof = va ? a.n - 1 : f.n - 1;
  const double t = boost::math::quantile(boost::math::students_t(dof), 0.5 + level / 2);
  return {mid - t * se, mid + t * se};
}

}  // namespace

std::optional<MappedValue> internal_stress_ratio_at(std::span<const RunObservables> runs, double x_c,
                                                    const Interval& x_c68, const Interval& x_c95) {
  const std::set<double> ratios = nearest_ratios(runs, x_c);
  if (ratios.size() < 2) return std::nullopt;
  const Line line = fit_line(runs, ratios);
  MappedValue v;
  v.value = line.at(x_c);
  v.interval68 = mapped(x_c68, line, quantile_of(kOneSigma));
  v.interval95 = mapped(x_c95, line, quantile_of(0.95));
  return v;
}

std::optional<MappedValue> boundary_value_at(std::span<const RunObservables> runs, double x_c, Observable which) {
  const std::vector<double> arrested = side_values(runs, x_c, true, which);
  const std::vector<double> flowing = side_values(runs, x_c, false, which);
  if (arrested.empty() || flowing.empty()) return std::nullopt;
  const SideStats a = stats_of(arrested), f = stats_of(flowing);
  MappedValue v;
  v.value = (a.mean + f.mean) / 2;
  v.interval68 = welch_interval(a, f, kOneSigma);
  v.interval95 = welch_interval(a, f, 0.95);
  return v;
}

}  // namespace flowarrest::analysis
