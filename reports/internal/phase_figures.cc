// Fig. 2: the steady states on phi-mu axes (a), and shifted and normalised by their
// boundary's critical values (b).
#include <fmt/format.h>

#include "reports/internal/figure_builders.h"

namespace flowarrest::reports::internal {

namespace {

// Titles say when one side of the transition is missing, so a one-sided figure is not read as
// a phase diagram.
void note_missing_sides(const Scatter& scatter, const std::string& figure, std::string& title,
                        std::vector<std::string>& notes) {
  if (!scatter.any_flow) {
    title += " (no flowing state points)";
    notes.push_back(figure + ": no flowing state points");
  }
  if (!scatter.any_arrest) {
    title += " (no arrested state points)";
    notes.push_back(figure + ": no arrested state points");
  }
}

std::vector<std::string> with_keys(std::vector<std::string> terms, const std::vector<Boundary>& boundaries) {
  for (auto& k : colour_keys(boundaries)) terms.push_back(std::move(k));
  for (auto& k : outcome_keys()) terms.push_back(std::move(k));
  return terms;
}

}  // namespace

Figure phase_diagram(const FigureInput& in) {
  const auto boundaries = boundaries_of(in.points);
  Figure figure;
  Plot plot;
  const Scatter scatter = outcome_scatter(plot, boundaries, in.points, [](const db::StatePoint& sp) -> std::optional<PointXY> {
    const auto mu = measured(sp.measured, "mu"), phi = measured(sp.measured, "phi");
    if (!mu || !phi) return std::nullopt;
    return PointXY{mu->mean, phi->mean, mu->error, phi->error};
  }, true);
  if (scatter.points == 0) return {.plot = std::nullopt, .why_not = "no state point with measured phi and mu", .notes = {}};
  std::string title = "Steady states, campaign " + in.campaign;
  note_missing_sides(scatter, "phase_diagram", title, figure.notes);
  plot.script = frame(title) + "set xlabel 'mu = tau/p'\nset ylabel 'phi'\n"
                "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n" +
                plot_command(with_keys(scatter.terms, boundaries));
  figure.plot = std::move(plot);
  return figure;
}

Figure phase_collapse(const FigureInput& in) {
  const auto boundaries = boundaries_of(in.points);
  Figure figure;
  std::vector<Boundary> normalised;
  std::string left_out;
  for (const auto& b : boundaries) {
    const db::RunCoordinates at{b.mu_s, 0, b.pressure, b.n, 0};
    const auto mu_c = critical_value(in, at, "mu_c"), phi_c = critical_value(in, at, "phi_c");
    if (mu_c && phi_c && *mu_c > 0 && *phi_c > 0) {
      normalised.push_back(b);
    } else {
      left_out += (left_out.empty() ? "" : ", ") + b.label;
    }
  }
  if (normalised.empty()) {
    return {.plot = std::nullopt, .why_not = "no boundary has bracketed mu_c and phi_c", .notes = {}};
  }
  Plot plot;
  const Scatter scatter = outcome_scatter(plot, normalised, in.points, [&](const db::StatePoint& sp) -> std::optional<PointXY> {
    const auto mu = measured(sp.measured, "mu"), phi = measured(sp.measured, "phi");
    const auto mu_c = critical_value(in, sp.at, "mu_c"), phi_c = critical_value(in, sp.at, "phi_c");
    if (!mu || !phi || !mu_c || !phi_c) return std::nullopt;
    return PointXY{(mu->mean - *mu_c) / *mu_c, (phi->mean - *phi_c) / *phi_c, mu->error / *mu_c, phi->error / *phi_c};
  }, true);
  if (scatter.points == 0) {
    return {.plot = std::nullopt, .why_not = "no state point with measured phi and mu at a bracketed boundary", .notes = {}};
  }
  std::string title = "Steady states normalised by mu_c and phi_c, campaign " + in.campaign;
  if (!left_out.empty()) {
    title += " (left out, no bracketed mu_c and phi_c: " + left_out + ")";
    figure.notes.push_back("phase_collapse: left out, no bracketed mu_c and phi_c: " + left_out);
  }
  note_missing_sides(scatter, "phase_collapse", title, figure.notes);
  plot.script = frame(title) +
                "set xlabel '(mu - mu_c) / mu_c'\nset ylabel '(phi - phi_c) / phi_c'\n"
                "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n"
                "set xzeroaxis lt -1 dt 2\nset yzeroaxis lt -1 dt 2\n" +
                plot_command(with_keys(scatter.terms, normalised));
  figure.plot = std::move(plot);
  return figure;
}

}  // namespace flowarrest::reports::internal
