#include "campaign/refinement.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <optional>
#include <string>

#include "analysis/design.h"
#include "analysis/outcome_model.h"

namespace flowarrest::campaign {
namespace {

constexpr double kRatioResolution = 1e-6;
constexpr double kRatioSteps = 1e6;  // 1 / kRatioResolution, exact as a double

// Dividing the integer count of steps by an exact 1e6 gives the double nearest to the decimal,
// so 0.35 comes out as the literal 0.35 of a config file.
double rounded_ratio(double ratio) { return std::round(ratio * kRatioSteps) / kRatioSteps; }

struct RatioBracket {
  double arrested = 0, flowing = 0;
};

std::optional<RatioBracket> applied_ratio_bracket(const std::vector<db::StatePoint>& points) {
  double lowest_flowing = std::numeric_limits<double>::infinity();
  for (const auto& point : points) {
    if (point.outcome == "flow") lowest_flowing = std::min(lowest_flowing, point.at.stress_ratio);
  }
  double highest_arrested = -std::numeric_limits<double>::infinity();
  for (const auto& point : points) {
    if (point.outcome == "arrest" && point.at.stress_ratio < lowest_flowing) {
      highest_arrested = std::max(highest_arrested, point.at.stress_ratio);
    }
  }
  if (!std::isfinite(lowest_flowing) || !std::isfinite(highest_arrested)) return std::nullopt;
  return RatioBracket{highest_arrested, lowest_flowing};
}

struct Interval {
  double low = 0, high = 0;
  double width() const { return high - low; }
};

// Only mixed points can lie strictly inside the bracket: an arrested or flowing one there
// would have become a side.
Interval widest_free_part(const RatioBracket& bracket, const std::vector<db::StatePoint>& points) {
  std::vector<double> edges{bracket.arrested, bracket.flowing};
  for (const auto& point : points) {
    if (point.at.stress_ratio > bracket.arrested && point.at.stress_ratio < bracket.flowing) {
      edges.push_back(point.at.stress_ratio);
    }
  }
  std::sort(edges.begin(), edges.end());
  Interval widest{edges[0], edges[1]};
  for (std::size_t i = 1; i + 1 < edges.size(); ++i) {
    const Interval part{edges[i], edges[i + 1]};
    if (part.width() > widest.width()) widest = part;
  }
  return widest;
}

bool exists_at(const std::vector<db::StatePoint>& points, double ratio) {
  return std::any_of(points.begin(), points.end(), [&](const db::StatePoint& point) {
    return std::abs(point.at.stress_ratio - ratio) < kRatioResolution / 2;
  });
}

bool any_pending(const std::vector<db::StatePoint>& points) {
  return std::any_of(points.begin(), points.end(), [](const db::StatePoint& point) { return point.outcome == "pending"; });
}

std::optional<StatePointChoice> bisection_choice(const std::vector<db::StatePoint>& points,
                                                 const RefinementSettings& settings, int points_already_added) {
  const std::vector<double> ratios = next_stress_ratios(points, settings, points_already_added);
  if (ratios.empty()) return std::nullopt;
  const auto bracket = applied_ratio_bracket(points);
  return StatePointChoice{ratios.front(), fmt::format("bracket {:g} .. {:g} wider than {:g}", bracket->arrested,
                                                      bracket->flowing, settings.tolerance)};
}

// What an arrested run costs against a flowing one near this boundary: the mean duration of
// the arrested runs at the highest stress ratio that holds an arrest, over the mean duration
// of the others (flows and undecided runs, which both ran to t_max and which the outcome model
// counts as flows), clamped to [0.05, 1]. The design's candidates lie near the boundary, where
// an arrest takes longest: arrests far below it stop much sooner, and their mean would make a
// point beside the gap, which tells little, look almost free. Runs without a duration are
// skipped; 1 (every run costs the same) without a duration on either side.
double arrest_cost_of(const std::vector<db::BoundaryRunRecord>& runs) {
  double highest_arrest = -std::numeric_limits<double>::infinity();
  for (const db::BoundaryRunRecord& run : runs) {
    if (run.outcome == "arrest" && std::isfinite(run.duration_tc)) highest_arrest = std::max(highest_arrest, run.at.stress_ratio);
  }
  double arrested = 0, flowing = 0;
  int n_arrested = 0, n_flowing = 0;
  for (const db::BoundaryRunRecord& run : runs) {
    if (!std::isfinite(run.duration_tc)) continue;
    if (run.outcome != "arrest") flowing += run.duration_tc, ++n_flowing;
    else if (run.at.stress_ratio == highest_arrest) arrested += run.duration_tc, ++n_arrested;
  }
  if (n_arrested == 0 || n_flowing == 0) return 1.0;
  const double ratio = (arrested / n_arrested) / (flowing / n_flowing);
  if (!std::isfinite(ratio)) return 1.0;  // flows that lasted no time: no scale to compare with
  return std::clamp(ratio, 0.05, 1.0);
}

std::optional<StatePointChoice> likelihood_choice(const std::vector<db::StatePoint>& points,
                                                  const std::vector<db::BoundaryRunRecord>& runs,
                                                  const RefinementSettings& settings, int points_already_added) {
  if (any_pending(points)) return std::nullopt;
  std::vector<analysis::BinaryOutcome> outcomes;
  outcomes.reserve(runs.size());
  for (const db::BoundaryRunRecord& run : runs) outcomes.push_back({run.at.stress_ratio, run.outcome == "arrest"});
  analysis::DesignSettings design;
  design.tolerance = settings.tolerance;
  design.seeds = settings.seeds;
  design.max_points = settings.max_points;
  design.resolution = kRatioResolution;
  design.arrest_cost = arrest_cost_of(runs);
  const auto ratio = analysis::next_stress_ratio(analysis::Design::kLikelihood, outcomes, design, points_already_added);
  if (!ratio) return std::nullopt;
  const analysis::ThresholdEstimate now = analysis::fit_outcome_model(outcomes);
  std::string reason = fmt::format("95% interval on x_c {:.6g} .. {:.6g} over {} runs, half-width above {:g}",
                                    now.interval95.low, now.interval95.high, outcomes.size(), settings.tolerance);
  if (design.arrest_cost < 1) reason += fmt::format("; an arrest costs {:.3g} of a flow", design.arrest_cost);
  return StatePointChoice{*ratio, reason};
}

}  // namespace

std::string to_string(RefinementDesign design) {
  return design == RefinementDesign::kLikelihood ? "likelihood" : "bisection";
}

std::optional<RefinementDesign> parse_refinement_design(std::string_view name) {
  if (name == "bisection") return RefinementDesign::kBisection;
  if (name == "likelihood") return RefinementDesign::kLikelihood;
  return std::nullopt;
}

std::optional<StatePointChoice> choose_state_point(const std::vector<db::StatePoint>& group_points,
                                                   const std::vector<db::BoundaryRunRecord>& group_runs,
                                                   const RefinementSettings& settings, int points_already_added) {
  switch (settings.design) {
    case RefinementDesign::kBisection: return bisection_choice(group_points, settings, points_already_added);
    case RefinementDesign::kLikelihood:
      return likelihood_choice(group_points, group_runs, settings, points_already_added);
  }
  return std::nullopt;
}

std::vector<double> next_stress_ratios(const std::vector<db::StatePoint>& group_points,
                                       const RefinementSettings& settings, int points_already_added) {
  if (any_pending(group_points) || points_already_added >= settings.max_points) return {};
  const auto bracket = applied_ratio_bracket(group_points);
  if (!bracket || bracket->flowing - bracket->arrested <= settings.tolerance) return {};
  const double midpoint = rounded_ratio((bracket->arrested + bracket->flowing) / 2);
  if (!exists_at(group_points, midpoint)) return {midpoint};
  const Interval part = widest_free_part(*bracket, group_points);
  if (part.width() <= settings.tolerance) return {};
  const double proposal = rounded_ratio((part.low + part.high) / 2);
  if (exists_at(group_points, proposal)) return {};
  return {proposal};
}

}  // namespace flowarrest::campaign
