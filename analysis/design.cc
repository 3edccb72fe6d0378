#include "analysis/design.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "analysis/internal/normal_log_cdf.h"

namespace flowarrest::analysis {

std::string to_string(Design design) {
  switch (design) {
    case Design::kBisection: return "bisection";
    case Design::kUpAndDown: return "up-and-down";
    case Design::kNeyer: return "neyer";
    case Design::kLikelihood: return "likelihood";
  }
  return "unknown";
}

std::optional<Design> parse_design(std::string_view name) {
  for (Design d : {Design::kBisection, Design::kUpAndDown, Design::kNeyer, Design::kLikelihood}) {
    if (name == to_string(d)) return d;
  }
  return std::nullopt;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

// Rounded to the resolution. When it is the reciprocal of an integer (1e-6), dividing the
// integer count of steps by that integer gives the double nearest the decimal, so 0.35 comes
// out as the literal 0.35 of a config file.
double rounded(double x, double resolution) {
  const double steps = std::round(1 / resolution);
  if (steps >= 1 && std::fabs(steps * resolution - 1) < 1e-12) return std::round(x * steps) / steps;
  return std::round(x / resolution) * resolution;
}

// The runs at one stress ratio.
struct Point {
  double x = 0;
  int arrests = 0, flows = 0;
  bool arrested() const { return flows == 0; }
  bool flowing() const { return arrests == 0; }
};

std::vector<Point> points_of(std::span<const BinaryOutcome> runs) {
  std::vector<BinaryOutcome> sorted(runs.begin(), runs.end());
  std::sort(sorted.begin(), sorted.end(), [](const BinaryOutcome& a, const BinaryOutcome& b) { return a.x < b.x; });
  std::vector<Point> points;
  for (const BinaryOutcome& r : sorted) {
    if (points.empty() || points.back().x != r.x) points.push_back({r.x, 0, 0});
    (r.arrested ? points.back().arrests : points.back().flows) += 1;
  }
  return points;
}

bool exists_at(const std::vector<Point>& points, double x, double resolution) {
  return std::any_of(points.begin(), points.end(), [&](const Point& p) { return std::fabs(p.x - x) < resolution / 2; });
}

// The range of stress ratios the runs span: no design proposes outside it.
struct Range {
  double low = kInf, high = -kInf;
  double clamp(double x) const { return std::min(high, std::max(low, x)); }
};
Range range_of(const std::vector<Point>& points) { return {points.front().x, points.back().x}; }

// The campaign's bracket (campaign/refinement.cc): from the highest all-arrested state point
// below the lowest all-flowing one, to that one. Mixed points never become sides.
struct Bracket {
  double arrested = 0, flowing = 0;
  double width() const { return flowing - arrested; }
  double middle() const { return (arrested + flowing) / 2; }
};

std::optional<Bracket> point_bracket(const std::vector<Point>& points) {
  double lowest_flowing = kInf;
  for (const Point& p : points) {
    if (p.flowing()) lowest_flowing = std::min(lowest_flowing, p.x);
  }
  double highest_arrested = -kInf;
  for (const Point& p : points) {
    if (p.arrested() && p.x < lowest_flowing) highest_arrested = std::max(highest_arrested, p.x);
  }
  if (!std::isfinite(lowest_flowing) || !std::isfinite(highest_arrested)) return std::nullopt;
  return Bracket{highest_arrested, lowest_flowing};
}

// The widest part of the bracket free of state points (only mixed ones can lie inside).
Bracket widest_free_part(const Bracket& bracket, const std::vector<Point>& points) {
  std::vector<double> edges{bracket.arrested, bracket.flowing};
  for (const Point& p : points) {
    if (p.x > bracket.arrested && p.x < bracket.flowing) edges.push_back(p.x);
  }
  std::sort(edges.begin(), edges.end());
  Bracket widest{edges[0], edges[1]};
  for (std::size_t i = 1; i + 1 < edges.size(); ++i) {
    const Bracket part{edges[i], edges[i + 1]};
    if (part.width() > widest.width()) widest = part;
  }
  return widest;
}

// The run-level gap: from the highest arrest to the lowest flow (negative once they overlap).
struct Gap {
  double highest_arrest = -kInf, lowest_flow = kInf;
  double width() const { return lowest_flow - highest_arrest; }
  double middle() const { return (highest_arrest + lowest_flow) / 2; }
};

Gap gap_of(std::span<const BinaryOutcome> runs) {
  Gap g;
  for (const BinaryOutcome& r : runs) {
    if (r.arrested) g.highest_arrest = std::max(g.highest_arrest, r.x);
    else g.lowest_flow = std::min(g.lowest_flow, r.x);
  }
  return g;
}

// ---- bisection -------------------------------------------------------------------------------

std::optional<double> bisection(const std::vector<Point>& points, const DesignSettings& settings) {
  const auto bracket = point_bracket(points);
  if (!bracket) return std::nullopt;
  const double midpoint = rounded(bracket->middle(), settings.resolution);
  if (!exists_at(points, midpoint, settings.resolution)) return midpoint;
  const Bracket part = widest_free_part(*bracket, points);
  const double proposal = rounded(part.middle(), settings.resolution);
  if (exists_at(points, proposal, settings.resolution)) return std::nullopt;
  return proposal;
}

// ---- up-and-down -----------------------------------------------------------------------------

std::optional<double> up_and_down(std::span<const BinaryOutcome> runs, const std::vector<Point>& points,
                                  const DesignSettings& settings, int points_added) {
  const auto bracket = point_bracket(points);
  if (!bracket) return std::nullopt;
  const Range range = range_of(points);
  if (points_added == 0) return rounded(bracket->middle(), settings.resolution);
  // The last state point: the trailing runs at the last run's stress ratio.
  const double last = runs.back().x;
  int arrests = 0, flows = 0;
  for (std::size_t i = runs.size(); i-- > 0 && runs[i].x == last;) (runs[i].arrested ? arrests : flows) += 1;
  double next = last;
  if (arrests > flows) next = last + settings.width_guess;
  if (flows > arrests) next = last - settings.width_guess;
  return rounded(range.clamp(next), settings.resolution);
}

// ---- Neyer's D-optimal test ------------------------------------------------------------------

// The probit's weight phi(z)^2 / (Phi(z) Phi(-z)), from logarithms (it underflows in the tails).
double probit_weight(double z) {
  return std::exp(-z * z - std::log(2 * std::numbers::pi) - internal::normal_log_cdf(z) - internal::normal_log_cdf(-z));
}

// The Fisher information of the probit in (x_c, s), times s^2: sum of w [1, z; z, z^2] with
// z = (x - x_c) / s.
struct Information {
  double w = 0, wz = 0, wzz = 0;
  void add(double z, double runs) {
    const double weight = runs * probit_weight(z);
    w += weight;
    wz += weight * z;
    wzz += weight * z * z;
  }
  double determinant() const { return w * wzz - wz * wz; }
};

Information information_of(const std::vector<Point>& points, double x_c, double s) {
  Information info;
  for (const Point& p : points) info.add((p.x - x_c) / s, p.arrests + p.flows);
  return info;
}

// The stress ratio within `range` whose `seeds` runs maximise the determinant: a grid over
// x_c +- 5 s (where the weight is not negligible), polished by golden section.
double d_optimal(const std::vector<Point>& points, double x_c, double s, int seeds, Range range) {
  const Information base = information_of(points, x_c, s);
  auto det_with = [&](double x) {
    Information info = base;
    info.add((x - x_c) / s, seeds);
    return info.determinant();
  };
  const double low = range.clamp(x_c - 5 * s), high = range.clamp(x_c + 5 * s);
  if (!(high > low)) return range.clamp(x_c);
  constexpr int kGrid = 200;
  const double h = (high - low) / kGrid;
  int best = 0;
  double best_det = -kInf;
  for (int k = 0; k <= kGrid; ++k) {
    const double d = det_with(low + k * h);
    if (d > best_det) best_det = d, best = k;
  }
  double a = low + std::max(0, best - 1) * h, b = low + std::min(kGrid, best + 1) * h;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 60 && b - a > 1e-12; ++i) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (det_with(c) > det_with(d)) b = d;
    else a = c;
  }
  return (a + b) / 2;
}

std::optional<double> neyer(std::span<const BinaryOutcome> runs, const std::vector<Point>& points,
                            const ThresholdEstimate& estimate, const DesignSettings& settings, int points_added) {
  const Range range = range_of(points);
  if (estimate.fit == ThresholdFit::kEstimated) {
    // The maximum-likelihood phase: the fit, x_c held within the data and s at most their span.
    const double x_c = range.clamp(estimate.x_c);
    const double s = std::min(estimate.width, range.high - range.low);
    return rounded(d_optimal(points, x_c, s, settings.seeds, range), settings.resolution);
  }
  if (estimate.fit != ThresholdFit::kSeparated) return std::nullopt;
  // Replay sigma_g: the added points are the last points_added groups of `seeds` runs; each
  // one placed while the gap was within sigma_g shrank it by 0.8.
  double sigma_g = settings.width_guess;
  const std::size_t added_runs = std::min(runs.size(), static_cast<std::size_t>(points_added) * settings.seeds);
  for (std::size_t end = runs.size() - added_runs; end < runs.size(); end += settings.seeds) {
    const Gap before = gap_of(runs.first(end));
    if (before.width() >= 0 && before.width() <= sigma_g) sigma_g *= 0.8;
  }
  const Gap gap = gap_of(runs);
  if (gap.width() > sigma_g) return rounded(gap.middle(), settings.resolution);
  return rounded(d_optimal(points, gap.middle(), sigma_g, settings.seeds, range), settings.resolution);
}

// ---- the likelihood design -------------------------------------------------------------------

// The 95% half-width of the runs' outcome model, as the stopping rule reads it; the range of
// the data when the interval is unbounded.
double half_width(std::span<const BinaryOutcome> runs, double cap) {
  const ThresholdEstimate e = fit_outcome_model(runs);
  if (!e.has_value() || !e.interval95.bounded()) return cap;
  return std::min(cap, e.interval95.half_width());
}

struct Candidate {
  double x;
  double p_arrest;  // the predictive probability that one of its runs arrests
  bool together;    // under a sharp step its seeds all arrest or all flow
};

// The predictive probabilities of k = 0..seeds arrests among the candidate's runs.
std::vector<double> arrest_counts(const Candidate& c, int seeds) {
  std::vector<double> prob(seeds + 1, 0.0);
  if (c.together) {
    prob[0] = 1 - c.p_arrest, prob[seeds] = c.p_arrest;
    return prob;
  }
  for (int k = 0; k <= seeds; ++k) {
    const double log_choose = std::lgamma(seeds + 1.0) - std::lgamma(k + 1.0) - std::lgamma(seeds - k + 1.0);
    prob[k] = std::exp(log_choose) * std::pow(c.p_arrest, k) * std::pow(1 - c.p_arrest, seeds - k);
  }
  return prob;
}

// What an outcome costs: nothing when its interval reaches the target, since the boundary
// stops there; otherwise one plus its half-width. The chance of stopping at the next point
// thus weighs most, and the narrowest interval decides among candidates that cannot stop.
// The plain expected half-width needed a few more runs (bench/RESULTS.md, 2026-12-21): it
// cannot tell a narrowing that crosses the tolerance from one just as large that does not.
double cost(double half_width, double tolerance) { return half_width <= tolerance ? 0 : 1 + half_width; }

// The expected score after a candidate's runs, over the outcomes that are not negligible, and
// the probability those outcomes hold (1 less what was left out).
struct Expectation {
  double score = 0, mass = 0;
};

Expectation expected_cost(std::span<const BinaryOutcome> runs, const Candidate& c, const DesignSettings& settings,
                          double cap) {
  // Outcomes this rare cannot change the choice and would each cost a fit.
  constexpr double kNegligible = 1e-3;
  std::vector<BinaryOutcome> with(runs.begin(), runs.end());
  with.resize(runs.size() + settings.seeds);
  const std::vector<double> prob = arrest_counts(c, settings.seeds);
  Expectation expected;
  for (int k = 0; k <= settings.seeds; ++k) {
    if (prob[k] < kNegligible) continue;
    for (int i = 0; i < settings.seeds; ++i) with[runs.size() + i] = {c.x, i < k};
    expected.score += prob[k] * cost(half_width(with, cap), settings.tolerance);
    expected.mass += prob[k];
  }
  return expected;
}

// What a candidate's runs are expected to cost, in runs that flow to t_max.
double expected_run_cost(const Candidate& c, const DesignSettings& settings) {
  return settings.seeds * (c.p_arrest * settings.arrest_cost + (1 - c.p_arrest));
}

// With a fit: its estimate, the D-optimal two-point design of the probit (x_c +- 1.138 s) and
// the bracket's midpoint.
std::vector<double> candidates_with_fit(const ThresholdEstimate& estimate, const std::vector<Point>& points,
                                        double cap) {
  const double s = std::min(estimate.width, cap);
  std::vector<double> xs;
  for (double z : {0.0, -1.138, 1.138}) xs.push_back(estimate.x_c + z * s);
  if (const auto bracket = point_bracket(points)) xs.push_back(bracket->middle());
  return xs;
}

// x_c's own error (its 95% half-width over 1.96) widens the step, so that an uncertain estimate
// does not promise a sure outcome.
double predictive_arrest(const ThresholdEstimate& estimate, double x, double cap) {
  const double s = std::min(estimate.width, cap);
  const double x_c_error = estimate.interval95.bounded() ? estimate.interval95.half_width() / 1.96 : 0.0;
  return normal_cdf((estimate.x_c - x) / std::hypot(s, x_c_error));
}

// Under separation, a sharp step anywhere in the gap, uniformly: a point inside it arrests
// with the share of the gap above it. Besides fractions of the gap, a point halfway to the
// next stress ratio on either side, which goes the way of its side: the penalised profile's
// interval widens when a narrow gap has few runs beside it, which bisection cannot see.
std::vector<Candidate> candidates_under_separation(std::span<const BinaryOutcome> runs,
                                                   const std::vector<Point>& points, Range range) {
  const Gap gap = gap_of(runs);
  std::vector<Candidate> candidates;
  if (gap.width() > 0) {
    for (double f : {1.0 / 6, 1.0 / 3, 0.5, 2.0 / 3, 5.0 / 6}) {
      candidates.push_back({gap.highest_arrest + f * gap.width(), 1 - f, true});
    }
  }
  double below = range.low, above = range.high;
  for (const Point& p : points) {
    if (p.x < gap.highest_arrest) below = std::max(below, p.x);
    if (p.x > gap.lowest_flow) above = std::min(above, p.x);
  }
  if (below < gap.highest_arrest) candidates.push_back({(below + gap.highest_arrest) / 2, 1, true});
  if (above > gap.lowest_flow) candidates.push_back({(above + gap.lowest_flow) / 2, 0, true});
  return candidates;
}

std::optional<double> likelihood(std::span<const BinaryOutcome> runs, const std::vector<Point>& points,
                                 const ThresholdEstimate& estimate, const DesignSettings& settings) {
  const Range range = range_of(points);
  const double cap = range.high - range.low;
  std::vector<Candidate> candidates;
  if (estimate.fit == ThresholdFit::kEstimated) {
    for (double x : candidates_with_fit(estimate, points, cap)) {
      candidates.push_back({x, predictive_arrest(estimate, x, cap), false});
    }
  } else if (estimate.fit == ThresholdFit::kSeparated) {
    candidates = candidates_under_separation(runs, points, range);
  }
  // With equal costs, the candidate of least expected score. With cheaper arrests, the one
  // that buys the most expected reduction of the current score per unit of expected cost: a
  // point on the arrested side, whose runs stop early, may narrow the interval less and still
  // be worth more. A greedy rate, not a plan over the points to come: it is the one-step
  // look-ahead above, divided by the price of the step. Only candidates expected to reduce the
  // score compete on the rate, so that a cheap point that teaches nothing is never chosen over
  // one that does; when none is, the least expected score as with equal costs, which keeps the
  // design proposing what its score prefers until the stopping rule ends it.
  const bool weigh_costs = settings.arrest_cost < 1;
  const double score_now = weigh_costs ? cost(half_width(runs, cap), settings.tolerance) : 0.0;
  // Below this a reduction is the fits' rounding, not information.
  constexpr double kNoGain = 1e-9;
  std::optional<double> best, best_rate_x;
  double best_cost = kInf, best_rate = 0;
  for (Candidate c : candidates) {
    c.x = rounded(range.clamp(c.x), settings.resolution);
    c.p_arrest = std::clamp(c.p_arrest, 0.0, 1.0);
    if (!std::isfinite(c.x) || !std::isfinite(c.p_arrest)) continue;
    const Expectation expected = expected_cost(runs, c, settings, cap);
    if (expected.score < best_cost) best_cost = expected.score, best = c.x;
    if (!weigh_costs || !(expected.mass > 0)) continue;
    // The outcomes left out as negligible would otherwise count as a score of 0 (a stop): the
    // rate reads the expectation over the outcomes kept, so that dropping them gains nothing.
    const double gain = score_now - expected.score / expected.mass;
    if (!(gain > kNoGain)) continue;
    const double rate = gain / expected_run_cost(c, settings);
    if (rate > best_rate) best_rate = rate, best_rate_x = c.x;
  }
  return best_rate_x ? best_rate_x : best;
}

bool valid(const DesignSettings& s) {
  return std::isfinite(s.tolerance) && s.tolerance > 0 && s.seeds >= 1 && std::isfinite(s.resolution) &&
         s.resolution > 0 && std::isfinite(s.width_guess) && s.width_guess > 0 && s.arrest_cost > 0 &&
         s.arrest_cost <= 1;
}

}  // namespace

std::optional<double> next_stress_ratio(Design design, std::span<const BinaryOutcome> runs,
                                        const DesignSettings& settings, int points_added) {
  if (!valid(settings) || points_added >= settings.max_points || runs.empty()) return std::nullopt;
  if (!std::all_of(runs.begin(), runs.end(), [](const BinaryOutcome& r) { return std::isfinite(r.x); })) return std::nullopt;
  const std::vector<Point> points = points_of(runs);
  const ThresholdEstimate estimate = fit_outcome_model(runs);
  // Nothing to add without an arrest below a flow: one side only, a single stress ratio, no trend.
  if (!estimate.has_value()) return std::nullopt;
  if (estimate.interval95.bounded() && estimate.interval95.half_width() <= settings.tolerance) return std::nullopt;
  std::optional<double> proposal;
  switch (design) {
    case Design::kBisection: proposal = bisection(points, settings); break;
    case Design::kUpAndDown: proposal = up_and_down(runs, points, settings, points_added); break;
    case Design::kNeyer: proposal = neyer(runs, points, estimate, settings, points_added); break;
    case Design::kLikelihood: proposal = likelihood(runs, points, estimate, settings); break;
  }
  if (!proposal || !std::isfinite(*proposal)) return std::nullopt;
  return proposal;
}

}  // namespace flowarrest::analysis
