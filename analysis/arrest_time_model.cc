#include "analysis/arrest_time_model.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multimin.h>

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <set>
#include <vector>

#include "analysis/internal/normal_log_cdf.h"

namespace flowarrest::analysis {

const char* to_string(DivergenceFit fit) {
  switch (fit) {
    case DivergenceFit::kEstimated: return "estimated";
    case DivergenceFit::kTooFewArrests: return "too-few-arrests";
    case DivergenceFit::kNoDivergence: return "no-divergence";
  }
  return "unknown";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kBits = 40;
constexpr double kOneSigma = 0.6826894921370859;

// The runs at one trial x_c as the censored regression sees them: y = log t (centred on the
// arrests' mean, for the optimiser's sake), u = log(x_c - x). Runs at x >= x_c contribute
// probability 1 and drop out.
struct Regression {
  std::vector<double> y, u;            // arrested
  std::vector<double> y_max, u_max;    // flowed below x_c: right-censored at y_max
  double y_shift = 0;
};

Regression regression_at(std::span<const TimedOutcome> runs, double x_c, double y_shift) {
  Regression r;
  r.y_shift = y_shift;
  for (const TimedOutcome& run : runs) {
    if (!(run.x < x_c)) continue;
    const double y = std::log(run.time) - y_shift, u = std::log(x_c - run.x);
    if (run.arrested) r.y.push_back(y), r.u.push_back(u);
    else r.y_max.push_back(y), r.u_max.push_back(u);
  }
  return r;
}

// Olsen's parameters: theta = (h0, h1, log tau) with tau = 1/sigma, h0 = log A / sigma,
// h1 = -beta / sigma. The negative log-likelihood and its gradient.
double minus_log_likelihood(const Regression& r, const double* theta, double* gradient) {
  const double h0 = theta[0], h1 = theta[1], tau = std::exp(theta[2]);
  double l = 0, g0 = 0, g1 = 0, gtau = 0;
  for (std::size_t i = 0; i < r.y.size(); ++i) {
    const double res = tau * r.y[i] - h0 - h1 * r.u[i];
    l += std::log(tau) - 0.5 * res * res - 0.5 * std::log(2 * std::numbers::pi);
    g0 += res, g1 += res * r.u[i], gtau += 1 / tau - res * r.y[i];
  }
  for (std::size_t i = 0; i < r.y_max.size(); ++i) {
    const double s = h0 + h1 * r.u_max[i] - tau * r.y_max[i];
    const double log_phi = internal::normal_log_cdf(s);
    const double mills = std::exp(-0.5 * s * s - 0.5 * std::log(2 * std::numbers::pi) - log_phi);
    l += log_phi;
    g0 += mills, g1 += mills * r.u_max[i], gtau -= mills * r.y_max[i];
  }
  if (gradient) gradient[0] = -g0, gradient[1] = -g1, gradient[2] = -gtau * tau;
  return -l;
}

double gsl_f(const gsl_vector* v, void* p) {
  return minus_log_likelihood(*static_cast<const Regression*>(p), v->data, nullptr);
}
void gsl_df(const gsl_vector* v, void* p, gsl_vector* g) {
  minus_log_likelihood(*static_cast<const Regression*>(p), v->data, g->data);
}
void gsl_fdf(const gsl_vector* v, void* p, double* f, gsl_vector* g) {
  *f = minus_log_likelihood(*static_cast<const Regression*>(p), v->data, g->data);
}

struct TobitFit {
  double log_likelihood = -kInf, log_A = kNaN, beta = kNaN, sigma = kNaN;
};

// Least squares over the arrests alone: the optimiser's start.
void least_squares_start(const Regression& r, double* theta) {
  const double n = static_cast<double>(r.y.size());
  double mu = 0, mv = 0;
  for (std::size_t i = 0; i < r.y.size(); ++i) mu += r.u[i] / n, mv += r.y[i] / n;
  double suu = 0, suv = 0;
  for (std::size_t i = 0; i < r.y.size(); ++i) suu += (r.u[i] - mu) * (r.u[i] - mu), suv += (r.u[i] - mu) * (r.y[i] - mv);
  const double c1 = suu > 0 ? suv / suu : 0, c0 = mv - c1 * mu;
  double ss = 0;
  for (std::size_t i = 0; i < r.y.size(); ++i) ss += std::pow(r.y[i] - c0 - c1 * r.u[i], 2);
  const double sigma = std::max(std::sqrt(ss / n), 1e-3);
  theta[0] = c0 / sigma, theta[1] = c1 / sigma, theta[2] = -std::log(sigma);
}

// The censored regression's maximum at one x_c, by GSL's BFGS: the likelihood is concave in
// (h0, h1, tau), so the maximum is unique.
TobitFit fit_tobit(const Regression& r) {
  gsl_multimin_function_fdf f{&gsl_f, &gsl_df, &gsl_fdf, 3, const_cast<Regression*>(&r)};
  std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> start(gsl_vector_alloc(3), &gsl_vector_free);
  least_squares_start(r, start->data);
  std::unique_ptr<gsl_multimin_fdfminimizer, decltype(&gsl_multimin_fdfminimizer_free)> solver(
      gsl_multimin_fdfminimizer_alloc(gsl_multimin_fdfminimizer_vector_bfgs2, 3), &gsl_multimin_fdfminimizer_free);
  gsl_multimin_fdfminimizer_set(solver.get(), &f, start.get(), 0.1, 0.1);
  for (int iteration = 0; iteration < 500; ++iteration) {
    if (gsl_multimin_fdfminimizer_iterate(solver.get()) != GSL_SUCCESS) break;  // no further progress
    if (gsl_multimin_test_gradient(solver->gradient, 1e-9) == GSL_SUCCESS) break;
  }
  const double* theta = solver->x->data;
  const double sigma = std::exp(-theta[2]);
  return {-solver->f, r.y_shift + theta[0] * sigma, -theta[1] * sigma, sigma};
}

struct Setup {
  double highest_arrest = -kInf, span = 0, y_shift = 0;
  int arrests = 0;
};

Setup setup_of(std::span<const TimedOutcome> runs) {
  Setup s;
  double lo = kInf, hi = -kInf;
  for (const TimedOutcome& r : runs) {
    lo = std::min(lo, r.x), hi = std::max(hi, r.x);
    if (r.arrested) s.highest_arrest = std::max(s.highest_arrest, r.x), s.y_shift += std::log(r.time), ++s.arrests;
  }
  s.span = hi - lo;
  if (s.arrests > 0) s.y_shift /= s.arrests;
  return s;
}

double profile_at(std::span<const TimedOutcome> runs, const Setup& s, double x_c) {
  if (!(x_c > s.highest_arrest)) return -kInf;
  return fit_tobit(regression_at(runs, x_c, s.y_shift)).log_likelihood;
}

// x_c is searched as its distance above the highest arrest, on a log scale: the profile
// changes fastest where that distance is small.
struct Distances {
  double log_low, log_high;
};
Distances distances(const Setup& s) { return {std::log(1e-6 * s.span), std::log(10 * s.span)}; }

double x_at(const Setup& s, double log_d) { return s.highest_arrest + std::exp(log_d); }

struct Maximum {
  double log_d, log_likelihood;
};

Maximum maximise_profile(std::span<const TimedOutcome> runs, const Setup& s) {
  const Distances d = distances(s);
  constexpr int kGrid = 120;
  const double h = (d.log_high - d.log_low) / kGrid;
  int best = 0;
  double best_l = -kInf;
  for (int k = 0; k <= kGrid; ++k) {
    const double l = profile_at(runs, s, x_at(s, d.log_low + k * h));
    if (l > best_l) best_l = l, best = k;
  }
  const double lo = d.log_low + std::max(0, best - 1) * h, hi = d.log_low + std::min(kGrid, best + 1) * h;
  std::uintmax_t iterations = 200;
  const auto [log_d, minus_l] = boost::math::tools::brent_find_minima(
      [&](double v) { return -profile_at(runs, s, x_at(s, v)); }, lo, hi, kBits, iterations);
  return {log_d, -minus_l};
}

// Where the profile falls below `target` walking from the maximum; the end of the searched
// range (the highest arrest, or +inf) when it never does.
double crossing(std::span<const TimedOutcome> runs, const Setup& s, Maximum m, double target, int direction) {
  const Distances d = distances(s);
  auto excess = [&](double v) { return profile_at(runs, s, x_at(s, v)) - target; };
  const double step = (d.log_high - d.log_low) / 120;
  double inside = m.log_d;
  for (double v = m.log_d + direction * step; direction < 0 ? v >= d.log_low : v <= d.log_high; v += direction * step) {
    if (excess(v) < 0) {
      std::uintmax_t iterations = 100;
      const auto [a, b] = boost::math::tools::toms748_solve(excess, std::min(inside, v), std::max(inside, v),
                                                            boost::math::tools::eps_tolerance<double>(kBits), iterations);
      return x_at(s, (a + b) / 2);
    }
    inside = v;
  }
  return direction < 0 ? s.highest_arrest : kInf;
}

Interval interval_at(std::span<const TimedOutcome> runs, const Setup& s, Maximum m, double level, int observations) {
  const double target = m.log_likelihood - arrest_time_profile_drop(observations, level);
  return {crossing(runs, s, m, target, -1), crossing(runs, s, m, target, +1)};
}

bool enough_arrests(std::span<const TimedOutcome> runs) {
  std::set<double> xs;
  int arrests = 0;
  for (const TimedOutcome& r : runs) {
    if (r.arrested) xs.insert(r.x), ++arrests;
  }
  return arrests >= 5 && xs.size() >= 3;
}

}  // namespace

double arrest_time_profile_drop(int observations, double level) {
  const double dof = observations - 3;
  const double f = boost::math::quantile(boost::math::fisher_f(1, dof), level);
  return 0.5 * observations * std::log1p(f / dof);
}

double arrest_time_profile(std::span<const TimedOutcome> runs, double x_c) {
  return profile_at(runs, setup_of(runs), x_c);
}

DivergenceEstimate fit_arrest_time_model(std::span<const TimedOutcome> runs) {
  DivergenceEstimate e;
  e.runs = static_cast<int>(runs.size());
  for (const TimedOutcome& r : runs) e.arrests += r.arrested;
  if (!enough_arrests(runs)) return e;
  const Setup s = setup_of(runs);
  const Maximum m = maximise_profile(runs, s);
  const double x_c = x_at(s, m.log_d);
  const TobitFit best = fit_tobit(regression_at(runs, x_c, s.y_shift));
  if (!(best.beta > 0)) {
    e.fit = DivergenceFit::kNoDivergence;
    return e;
  }
  e.fit = DivergenceFit::kEstimated;
  e.x_c = x_c, e.log_A = best.log_A, e.beta = best.beta, e.sigma = best.sigma;
  for (const TimedOutcome& r : runs) e.censored += !r.arrested && r.x < x_c;
  e.interval68 = interval_at(runs, s, m, kOneSigma, e.arrests + e.censored);
  e.interval95 = interval_at(runs, s, m, 0.95, e.arrests + e.censored);
  return e;
}

}  // namespace flowarrest::analysis
