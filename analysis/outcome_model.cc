#include "analysis/outcome_model.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <numbers>
#include <optional>
#include <utility>

#include "analysis/internal/normal_log_cdf.h"

namespace flowarrest::analysis {

std::string to_string(ThresholdFit fit) {
  switch (fit) {
    case ThresholdFit::kEstimated: return "estimated";
    case ThresholdFit::kSeparated: return "separated";
    case ThresholdFit::kOneSided: return "one-sided";
    case ThresholdFit::kNoTrend: return "no-trend";
    case ThresholdFit::kTooFewRuns: return "too-few-runs";
  }
  return "unknown";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kBits = 40;  // brent's precision: far finer than any interval it feeds
constexpr double kOneSigma = 0.6826894921370859;  // the normal's mass within one standard deviation

struct Span {
  double min = kInf, max = -kInf;
  double width() const { return max - min; }
};

// The runs of a boundary with the distinct stress ratios they sit at: a campaign runs several
// seeds at each, and the terms of the likelihood and the penalty are the same for all of them,
// so each evaluation computes its log Phi and weights once a stress ratio, not once a run.
struct Runs {
  std::span<const BinaryOutcome> runs;
  std::vector<double> x;     // the distinct stress ratios
  std::vector<int> level;    // the index in x of each run's
};

Runs runs_of(std::span<const BinaryOutcome> runs) {
  Runs r{runs, {}, std::vector<int>(runs.size())};
  std::vector<int> order(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return runs[a].x < runs[b].x; });
  for (int i : order) {
    if (r.x.empty() || r.x.back() != runs[i].x) r.x.push_back(runs[i].x);
    r.level[i] = static_cast<int>(r.x.size()) - 1;
  }
  return r;
}

Span span_of(const Runs& r) {
  Span s;
  for (double x : r.x) {
    s.min = std::min(s.min, x);
    s.max = std::max(s.max, x);
  }
  return s;
}

// The log-likelihood plus Firth's (1993) penalty: half the log-determinant of the Fisher
// information of the probit in its linear parameters (eta = a + b x), the Jeffreys prior. It
// removes the O(1/n) bias of the estimate, keeps the slope finite under separation, and its
// profile's intervals hold their nominal coverage in small samples (Heinze & Schemper 2002).
// The weights phi^2 / (Phi (1 - Phi)) are formed from logarithms and scaled by the largest,
// for a steep slope makes every one of them underflow; the log Phi that give them are the
// likelihood's own. The terms come from the table of stress ratios but are summed run by
// run, in the runs' order: the same sums, to the last bit, as one term a run would give.
double penalised_log_likelihood(const Runs& r, double x_c, double slope) {
  thread_local std::vector<double> log_p, log_q, log_w;
  const std::size_t levels = r.x.size();
  log_p.resize(levels);
  log_q.resize(levels);
  log_w.resize(levels);
  double log_w_max = -kInf;
  for (std::size_t j = 0; j < levels; ++j) {
    const double eta = slope * (x_c - r.x[j]);
    log_p[j] = internal::normal_log_cdf(eta);
    log_q[j] = internal::normal_log_cdf(-eta);
    log_w[j] = -eta * eta - std::log(2 * std::numbers::pi) - log_p[j] - log_q[j];
    log_w_max = std::max(log_w_max, log_w[j]);
  }
  double log_likelihood = 0;
  for (std::size_t i = 0; i < r.runs.size(); ++i) log_likelihood += r.runs[i].arrested ? log_p[r.level[i]] : log_q[r.level[i]];
  // The determinant sum(w) sum(w x^2) - sum(w x)^2 is sum(w) times the weighted variance of x
  // about its weighted mean: no cancellation.
  for (std::size_t j = 0; j < levels; ++j) log_w[j] = std::exp(log_w[j] - log_w_max);  // now the weight
  const std::vector<double>& w = log_w;
  double sw = 0, swx = 0;
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    sw += w[r.level[i]];
    swx += w[r.level[i]] * r.runs[i].x;
  }
  const double mean = swx / sw;
  double swd2 = 0;
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    const double d = r.runs[i].x - mean;
    swd2 += w[r.level[i]] * d * d;
  }
  return log_likelihood + 0.5 * (2 * log_w_max + std::log(sw) + std::log(swd2));
}

// The slopes 1/s the profile searches, relative to the data's span: from a transition ten
// times wider than the data to one a millionth of it.
struct SlopeRange {
  double log_low, log_high;
};
SlopeRange slope_range(double span) { return {std::log(0.1 / span), std::log(1e6 / span)}; }

// At fixed x_c the log-likelihood is concave in the slope but the penalty is not, and near a
// stress ratio that holds several runs the sum can have two maxima: a grid of one point an
// e-fold finds the higher one's neighbourhood, and brent polishes it.
std::pair<double, double> best_slope(const Runs& runs, double x_c, SlopeRange range) {
  auto minus_l = [&](double u) { return -penalised_log_likelihood(runs, x_c, std::exp(u)); };
  const int cells = static_cast<int>(std::ceil(range.log_high - range.log_low));
  const double h = (range.log_high - range.log_low) / cells;
  int best = 0;
  double best_value = kInf;
  for (int k = 0; k <= cells; ++k) {
    const double value = minus_l(range.log_low + k * h);
    if (value < best_value) best_value = value, best = k;
  }
  std::uintmax_t iterations = 200;
  const auto [log_slope, minimum] = boost::math::tools::brent_find_minima(
      minus_l, range.log_low + std::max(0, best - 1) * h, range.log_low + std::min(cells, best + 1) * h, kBits,
      iterations);
  return {std::exp(log_slope), -minimum};
}

struct Maximum {
  double x_c, slope, log_likelihood;
};

// The profile's maximum: a grid over the data's range finds its neighbourhood (the profile
// need not be unimodal far from it), and brent polishes it.
Maximum maximise_profile(const Runs& runs, Span span, SlopeRange range) {
  constexpr int kGrid = 80;
  const double h = span.width() / kGrid;
  int best = 0;
  double best_l = -kInf;
  for (int k = 0; k <= kGrid; ++k) {
    const double l = best_slope(runs, span.min + k * h, range).second;
    if (l > best_l) best_l = l, best = k;
  }
  std::uintmax_t iterations = 200;
  const double lo = span.min + std::max(0, best - 1) * h, hi = span.min + std::min(kGrid, best + 1) * h;
  const auto [x_c, minus_l] = boost::math::tools::brent_find_minima(
      [&](double x) { return -best_slope(runs, x, range).second; }, lo, hi, kBits, iterations);
  return {x_c, best_slope(runs, x_c, range).first, -minus_l};
}

// Where the profile falls below `target`, walking from `from` (where it is above) in
// `direction`; infinite when it never does within a span beyond the data.
double profile_crossing(const Runs& runs, double from, double target, Span span,
                        SlopeRange range, int direction) {
  auto excess = [&](double x) { return best_slope(runs, x, range).second - target; };
  const double step = span.width() / 100;
  const double limit = direction < 0 ? span.min - span.width() : span.max + span.width();
  double inside = from;
  for (double x = from + direction * step; direction < 0 ? x >= limit : x <= limit; x += direction * step) {
    if (excess(x) < 0) {
      std::uintmax_t iterations = 100;
      const auto [a, b] = boost::math::tools::toms748_solve(
          excess, std::min(inside, x), std::max(inside, x), boost::math::tools::eps_tolerance<double>(kBits),
          iterations);
      return (a + b) / 2;
    }
    inside = x;
  }
  return direction < 0 ? -kInf : kInf;
}

// The x_c whose profile lies within chi^2_1(level)/2 of its maximum `top`, reached at `peak`.
Interval profile_interval(const Runs& runs, double peak, double top, Span span,
                          SlopeRange range, double level) {
  const double target = top - boost::math::quantile(boost::math::chi_squared(1), level) / 2;
  return {profile_crossing(runs, peak, target, span, range, -1), profile_crossing(runs, peak, target, span, range, +1)};
}

std::string format_bound(const char* relation, double x) { return fmt::format("{} {:g}", relation, x); }

// Too few stress ratios or one side only: no estimate. Nothing when both outcomes are there.
std::optional<ThresholdEstimate> degenerate_cases(std::span<const BinaryOutcome> runs, Span span, Interval gap) {
  ThresholdEstimate e;
  e.runs = static_cast<int>(runs.size());
  if (!(span.width() > 0)) return e;  // kTooFewRuns
  if (!std::isfinite(gap.high) || !std::isfinite(gap.low)) {
    e.fit = ThresholdFit::kOneSided;
    e.bound = std::isfinite(gap.high) ? format_bound("<", gap.high) : format_bound(">", gap.low);
    return e;
  }
  return std::nullopt;
}

// From the highest arrest to the lowest flow: the bracket when the first lies below the second.
Interval arrest_flow_gap(std::span<const BinaryOutcome> runs) {
  Interval gap{-kInf, kInf};
  for (const BinaryOutcome& r : runs) {
    if (r.arrested) gap.low = std::max(gap.low, r.x);
    else gap.high = std::min(gap.high, r.x);
  }
  return gap;
}

Interval hull(Interval a, Interval b) { return {std::min(a.low, b.low), std::max(a.high, b.high)}; }

}  // namespace

double profile_log_likelihood(std::span<const BinaryOutcome> runs, double x_c) {
  const Runs r = runs_of(runs);
  return best_slope(r, x_c, slope_range(span_of(r).width())).second;
}

ThresholdEstimate fit_outcome_model(std::span<const BinaryOutcome> outcomes) {
  const Runs runs = runs_of(outcomes);
  const Span span = span_of(runs);
  const Interval gap = arrest_flow_gap(outcomes);
  if (auto degenerate = degenerate_cases(outcomes, span, gap)) return *degenerate;
  const SlopeRange range = slope_range(span.width());
  const Maximum m = maximise_profile(runs, span, range);
  ThresholdEstimate e;
  e.runs = static_cast<int>(outcomes.size());
  // A slope at the range's shallow end: arrests sit above flows as much as below them.
  if (std::log(m.slope) <= range.log_low + 1e-6) {
    e.fit = ThresholdFit::kNoTrend;
    return e;
  }
  e.interval68 = profile_interval(runs, m.x_c, m.log_likelihood, span, range, kOneSigma);
  e.interval95 = profile_interval(runs, m.x_c, m.log_likelihood, span, range, 0.95);
  if (gap.low <= gap.high) {
    // Every arrest at or below every flow: the likelihood alone has no maximum at a finite
    // slope, and the penalty's is the prior's doing. Report the bracket's midpoint, and
    // intervals that hold at least the bracket.
    e.fit = ThresholdFit::kSeparated;
    e.x_c = (gap.low + gap.high) / 2;
    e.interval68 = hull(e.interval68, gap);
    e.interval95 = hull(e.interval95, gap);
    return e;
  }
  e.fit = ThresholdFit::kEstimated;
  e.x_c = m.x_c;
  e.width = 1 / m.slope;
  return e;
}

}  // namespace flowarrest::analysis
