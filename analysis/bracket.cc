#include "analysis/bracket.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "analysis/state_point_groups.h"
#include "analysis/line_fit.h"

namespace flowarrest::analysis {
namespace {


std::string number(double x) { return fmt::format("{:.6g}", x); }

std::string count_of(std::size_t count, std::string_view noun) {
  return fmt::format("{} {}{}", count, noun, count == 1 ? "" : "s");
}

std::string joined(const std::vector<std::string>& parts) {
  std::string text;
  for (const auto& part : parts) {
    if (part.empty()) continue;
    if (!text.empty()) text += "; ";
    text += part;
  }
  return text;
}

double mu_of(const db::StatePoint& point) { return measured(point, "mu").mean; }

// The state points of one boundary, sorted by role.
struct Boundary {
  db::RunCoordinates at;
  const db::StatePoint* arrested = nullptr;  // the arrested point with the largest measured mu
  const db::StatePoint* flowing = nullptr;   // the flowing point with the smallest measured mu
  std::vector<const db::StatePoint*> decided;  // arrest, flow or mixed
  std::vector<const db::StatePoint*> mixed;
  std::size_t pending = 0;
  std::size_t failed = 0;  // state points whose runs all failed

  bool bracketed() const { return arrested && flowing; }
};

Boundary sort_boundary(const std::vector<db::StatePoint>& group) {
  Boundary boundary;
  boundary.at = group.front().at;
  for (const auto& point : group) {
    if (point.outcome == "arrest") {
      if (!boundary.arrested || mu_of(point) > mu_of(*boundary.arrested)) boundary.arrested = &point;
    } else if (point.outcome == "flow") {
      if (!boundary.flowing || mu_of(point) < mu_of(*boundary.flowing)) boundary.flowing = &point;
    } else if (point.outcome == "mixed") {
      boundary.mixed.push_back(&point);
    } else if (point.outcome == "failed") {
      ++boundary.failed;  // no physical outcome, on either side of the boundary
      continue;
    } else {
      ++boundary.pending;
      continue;
    }
    boundary.decided.push_back(&point);
  }
  return boundary;
}

std::string missing_sides(const Boundary& boundary) {
  if (!boundary.arrested && !boundary.flowing) return "no arrested or flowing state point";
  return boundary.arrested ? "no flowing state point" : "no arrested state point";
}

std::string mixed_note(const Boundary& boundary) {
  if (boundary.mixed.empty()) return "";
  if (!boundary.bracketed()) return count_of(boundary.mixed.size(), "mixed state point");
  const double low = std::min(boundary.arrested->at.stress_ratio, boundary.flowing->at.stress_ratio);
  const double high = std::max(boundary.arrested->at.stress_ratio, boundary.flowing->at.stress_ratio);
  const auto inside = static_cast<std::size_t>(
      std::count_if(boundary.mixed.begin(), boundary.mixed.end(), [&](const db::StatePoint* point) {
        return point->at.stress_ratio > low && point->at.stress_ratio < high;
      }));
  const std::size_t outside = boundary.mixed.size() - inside;
  return joined({inside ? count_of(inside, "mixed state point") + " inside" : "",
                 outside ? count_of(outside, "mixed state point") + " outside the bracket" : ""});
}

std::string bracket_note(const Boundary& boundary) {
  std::string inverted;
  if (boundary.bracketed() && mu_of(*boundary.arrested) > mu_of(*boundary.flowing)) {
    inverted = fmt::format("bracket inverted: arrested mu {} > flowing mu {}", number(mu_of(*boundary.arrested)),
                           number(mu_of(*boundary.flowing)));
  }
  return joined({inverted, mixed_note(boundary)});
}

db::CriticalValueRecord record_at(const db::RunCoordinates& at, std::string name, std::string note) {
  db::CriticalValueRecord r;
  r.mu_s = at.mu_s, r.pressure = at.pressure, r.n = at.n;
  r.name = std::move(name), r.note = std::move(note);
  return r;
}

db::CriticalValueRecord with_value(const db::RunCoordinates& at, std::string name, double value, double error,
                                   std::string note = {}) {
  db::CriticalValueRecord r = record_at(at, std::move(name), std::move(note));
  r.value = value, r.error = error;
  return r;
}

db::CriticalValueRecord without_value(const db::RunCoordinates& at, std::string name, std::string bound,
                                      std::string note = {}) {
  db::CriticalValueRecord r = record_at(at, std::move(name), std::move(note));
  r.bound = std::move(bound);
  return r;
}

using Records = std::vector<db::CriticalValueRecord>;

void add_counts(const Boundary& boundary, Records& out) {
  double runs = 0;
  for (const auto* point : boundary.decided) runs += point->done;
  const std::string left_out =
      joined({boundary.pending ? count_of(boundary.pending, "pending state point") + " not counted" : "",
              boundary.failed ? count_of(boundary.failed, "state point") + " whose runs all failed not counted" : ""});
  out.push_back(with_value(boundary.at, "state_points", static_cast<double>(boundary.decided.size()), 0, left_out));
  out.push_back(with_value(boundary.at, "runs", runs, 0, left_out));
}

struct BracketedQuantity {
  std::string_view record;
  std::string_view observable;
};
constexpr BracketedQuantity kBracketedQuantities[] = {
    {"mu_c", "mu"}, {"phi_c", "phi"}, {"Z_c", "Z"}, {"ac_c", "ac"}};

void add_bracketed(const Boundary& boundary, Records& out) {
  const std::string note = bracket_note(boundary);
  for (const auto& quantity : kBracketedQuantities) {
    const auto& arrested = measured(*boundary.arrested, quantity.observable);
    const auto& flowing = measured(*boundary.flowing, quantity.observable);
    const double half_difference = (flowing.mean - arrested.mean) / 2;
    // The midpoint's own standard error is sqrt(se_a^2 + se_f^2) / 2.
    const double error = std::sqrt(half_difference * half_difference +
                                   (arrested.error * arrested.error + flowing.error * flowing.error) / 4);
    out.push_back(with_value(boundary.at, std::string(quantity.record), (arrested.mean + flowing.mean) / 2, error,
                             note));
  }
}

std::string one_side_note(const Boundary& boundary, std::string_view observable) {
  const db::StatePoint* side = boundary.arrested ? boundary.arrested : boundary.flowing;
  if (!side) return "";
  const auto& value = measured(*side, observable);
  return fmt::format("{} side: {} = {} +/- {} at tau_a/p_a = {}", boundary.arrested ? "arrested" : "flowing",
                     observable, number(value.mean), number(value.error), number(side->at.stress_ratio));
}

void add_unbracketed(const Boundary& boundary, Records& out) {
  const std::string unbracketed = "unbracketed (" + missing_sides(boundary) + ")";
  const std::string mixed = mixed_note(boundary);
  for (const auto& quantity : kBracketedQuantities) {
    std::string bound = unbracketed;
    // All arrested up to some mu puts mu_c above it; everything flowing puts it below.
    if (quantity.record == "mu_c" && boundary.arrested) bound = "> " + number(mu_of(*boundary.arrested));
    if (quantity.record == "mu_c" && boundary.flowing) bound = "< " + number(mu_of(*boundary.flowing));
    out.push_back(without_value(boundary.at, std::string(quantity.record), bound,
                                joined({one_side_note(boundary, quantity.observable), mixed})));
  }
}

void add_jamming(const Boundary& boundary, Records& out) {
  const auto unsheared = std::find_if(boundary.decided.begin(), boundary.decided.end(),
                                      [](const db::StatePoint* point) { return point->at.stress_ratio == 0; });
  const db::StatePoint* point = unsheared == boundary.decided.end() ? nullptr : *unsheared;
  for (const auto& [record, observable] : {std::pair{"phi_J", "phi"}, std::pair{"Z_J", "Z"}}) {
    if (point && point->outcome == "arrest") {
      const auto& value = measured(*point, observable);
      out.push_back(with_value(boundary.at, record, value.mean, value.error));
    } else {
      out.push_back(without_value(boundary.at, record, "no arrested tau_a = 0 state point",
                                  point ? "the tau_a = 0 state point is " + point->outcome : ""));
    }
  }
}

void add_bracket_extent(const Boundary& boundary, Records& out) {
  if (boundary.arrested) {
    out.push_back(with_value(boundary.at, "bracket_low", boundary.arrested->at.stress_ratio, 0,
                             "applied tau_a/p_a of the arrested state point with the largest mu"));
  } else {
    out.push_back(without_value(boundary.at, "bracket_low", "no arrested state point"));
  }
  if (boundary.flowing) {
    out.push_back(with_value(boundary.at, "bracket_high", boundary.flowing->at.stress_ratio, 0,
                             "applied tau_a/p_a of the flowing state point with the smallest mu"));
  } else {
    out.push_back(without_value(boundary.at, "bracket_high", "no flowing state point"));
  }
  if (boundary.bracketed()) {
    const auto& arrested = measured(*boundary.arrested, "mu");
    const auto& flowing = measured(*boundary.flowing, "mu");
    out.push_back(with_value(boundary.at, "bracket_width", flowing.mean - arrested.mean,
                             std::hypot(arrested.error, flowing.error), bracket_note(boundary)));
  } else {
    out.push_back(without_value(boundary.at, "bracket_width", "unbracketed (" + missing_sides(boundary) + ")"));
  }
}

void add_divergence_fit(const Boundary& boundary, Records& out) {
  std::vector<double> stress_ratios, arrest_times;
  for (const auto* point : boundary.decided) {
    if (point->outcome != "arrest" || !point->mean_t_arrest_tc) continue;
    stress_ratios.push_back(point->at.stress_ratio);
    arrest_times.push_back(*point->mean_t_arrest_tc);
  }
  const auto result = fit_arrest_time_divergence(stress_ratios, arrest_times);
  if (!result.fit) {
    out.push_back(without_value(boundary.at, "mu_c_fit", "not fitted", result.why_not));
    out.push_back(without_value(boundary.at, "t_arrest_exponent", "not fitted", result.why_not));
    out.push_back(without_value(boundary.at, "t_arrest_amplitude", "not fitted", result.why_not));
    return;
  }
  const auto& fit = *result.fit;
  const std::string note = joined(
      {fmt::format("<t_arrest> = A (mu_c - tau_a/p_a)^-beta over {}, A = {}", count_of(fit.points, "arrested state point"),
                   number(fit.amplitude)),
       fit.degrees_of_freedom == 0 ? "no degrees of freedom left: error not estimated" : ""});
  out.push_back(with_value(boundary.at, "mu_c_fit", fit.mu_c, fit.mu_c_error, note));
  out.push_back(with_value(boundary.at, "t_arrest_exponent", fit.beta, fit.beta_error, note));
  out.push_back(with_value(boundary.at, "t_arrest_amplitude", fit.amplitude, 0, note));
}

// ---- the arrest-time divergence fit ----

// The best line log t = log A + slope log(mu_c - r) as a function of the search coordinate k,
// mu_c = max(r) + span 10^k: the fit's residual profile in mu_c.
class DivergenceProfile {
 public:
  DivergenceProfile(std::vector<double> stress_ratios, const std::vector<double>& arrest_times)
      : stress_ratios_(std::move(stress_ratios)) {
    for (double t : arrest_times) log_times_.push_back(std::log(t));
    const auto [low, high] = std::minmax_element(stress_ratios_.begin(), stress_ratios_.end());
    largest_ratio_ = *high;
    span_ = *high - *low;
  }

  double mu_c(double k) const { return largest_ratio_ + span_ * std::pow(10.0, k); }

  // Evaluated some 10^3 times a boundary: the distances' buffer is kept, not allocated anew.
  LineFit line(double k) const {
    const double candidate = mu_c(k);
    log_distances_.clear();
    for (double r : stress_ratios_) log_distances_.push_back(std::log(candidate - r));
    return fit_line(log_distances_, log_times_);
  }

  double residual(double k) const { return line(k).residual; }

 private:
  std::vector<double> stress_ratios_, log_times_;
  mutable std::vector<double> log_distances_;
  double largest_ratio_ = 0, span_ = 0;
};

constexpr double kLowestK = -4, kHighestK = 1;
constexpr int kGridPoints = 401;

std::vector<double> search_grid() {
  std::vector<double> ks(kGridPoints);
  for (int i = 0; i < kGridPoints; ++i) ks[i] = kLowestK + (kHighestK - kLowestK) * i / (kGridPoints - 1);
  return ks;
}

template <class Function>
double golden_section_minimum(const Function& f, double low, double high) {
  const double inverse_golden = (std::sqrt(5.0) - 1) / 2;
  double a = high - inverse_golden * (high - low), b = low + inverse_golden * (high - low);
  double fa = f(a), fb = f(b);
  for (int iteration = 0; iteration < 200 && high - low > 1e-13; ++iteration) {
    if (fa < fb) {
      high = b, b = a, fb = fa;
      a = high - inverse_golden * (high - low), fa = f(a);
    } else {
      low = a, a = b, fa = fb;
      b = low + inverse_golden * (high - low), fb = f(b);
    }
  }
  return fa < fb ? a : b;
}

// Where the residual first rises above threshold walking from k_best towards one end of the
// grid (the grid's end when it never does), refined by bisection.
double profile_crossing(const DivergenceProfile& profile, const std::vector<double>& grid, double k_best,
                        double threshold, bool upwards) {
  double inside = k_best;
  const auto beyond = [&](double k) { return upwards ? k > k_best : k < k_best; };
  const auto step = [&](std::size_t j) { return upwards ? grid[j] : grid[grid.size() - 1 - j]; };
  for (std::size_t j = 0; j < grid.size(); ++j) {
    const double k = step(j);
    if (!beyond(k)) continue;
    if (profile.residual(k) <= threshold) {
      inside = k;
      continue;
    }
    double outside = k;
    for (int iteration = 0; iteration < 100; ++iteration) {
      const double middle = (inside + outside) / 2;
      (profile.residual(middle) <= threshold ? inside : outside) = middle;
    }
    return inside;
  }
  return inside;
}

}  // namespace

ArrestTimeDivergenceFit fit_arrest_time_divergence(const std::vector<double>& stress_ratios,
                                                   const std::vector<double>& mean_arrest_times) {
  if (stress_ratios.size() != mean_arrest_times.size()) {
    throw std::invalid_argument("fit_arrest_time_divergence: as many stress ratios as arrest times needed");
  }
  std::vector<double> ratios, times;
  for (std::size_t i = 0; i < stress_ratios.size(); ++i) {
    if (stress_ratios[i] > 0 && mean_arrest_times[i] > 0 && std::isfinite(mean_arrest_times[i])) {
      ratios.push_back(stress_ratios[i]);
      times.push_back(mean_arrest_times[i]);
    }
  }
  const std::size_t distinct = std::set<double>(ratios.begin(), ratios.end()).size();
  if (distinct < 3) {
    return {.fit = std::nullopt,
            .why_not = fmt::format("needs at least 3 arrested points with arrest times at distinct tau_a/p_a > 0 "
                                   "(has {})",
                                   distinct)};
  }

  const DivergenceProfile profile(ratios, times);
  const auto grid = search_grid();
  std::vector<double> residuals;
  for (double k : grid) residuals.push_back(profile.residual(k));
  const auto best_index = static_cast<std::size_t>(std::min_element(residuals.begin(), residuals.end()) - residuals.begin());
  if (best_index == 0 || best_index + 1 == grid.size()) {
    return {.fit = std::nullopt,
            .why_not = fmt::format("no divergence resolved: the best mu_c is at the edge of the search range [{}, {}]",
                                   number(profile.mu_c(kLowestK)), number(profile.mu_c(kHighestK)))};
  }
  const double k_best = golden_section_minimum([&](double k) { return profile.residual(k); },
                                               grid[best_index - 1], grid[best_index + 1]);
  const LineFit best = profile.line(k_best);
  const double beta = -best.slope;
  if (!(beta > 0)) {
    return {.fit = std::nullopt,
            .why_not = fmt::format("arrest times do not grow towards mu_c (beta = {})", number(beta))};
  }

  ArrestTimeDivergence fit{.mu_c = profile.mu_c(k_best), .beta = beta, .amplitude = std::exp(best.intercept),
                           .points = static_cast<int>(ratios.size()),
                           .degrees_of_freedom = static_cast<int>(ratios.size()) - 3};
  if (fit.degrees_of_freedom > 0) {
    const double dof = fit.degrees_of_freedom;
    const double threshold = best.residual * (1 + 1 / dof);
    const double k_low = profile_crossing(profile, grid, k_best, threshold, false);
    const double k_high = profile_crossing(profile, grid, k_best, threshold, true);
    fit.mu_c_error = (profile.mu_c(k_high) - profile.mu_c(k_low)) / 2;
    // beta moves with mu_c along the interval; add its standard error at fixed mu_c.
    const double beta_spread = std::abs(profile.line(k_high).slope - profile.line(k_low).slope) / 2;
    // mu_c is a third fitted parameter, so dof = points - 3 rather than the line's points - 2.
    const double beta_standard_error = std::sqrt(best.residual / dof / best.x_sum_of_squares);
    fit.beta_error = std::hypot(beta_spread, beta_standard_error);
  }
  return {.fit = fit, .why_not = ""};
}

std::vector<db::CriticalValueRecord> estimate_critical_values(const std::vector<db::StatePoint>& points) {
  Records out;
  for (const auto& group : group_by_boundary(points)) {
    const Boundary boundary = sort_boundary(group);
    add_counts(boundary, out);
    if (boundary.bracketed()) {
      add_bracketed(boundary, out);
    } else {
      add_unbracketed(boundary, out);
    }
    add_jamming(boundary, out);
    add_bracket_extent(boundary, out);
    add_divergence_fit(boundary, out);
  }
  return out;
}

}  // namespace flowarrest::analysis
