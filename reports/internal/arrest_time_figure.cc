// The mean arrest time against tau_a/p_a per boundary (log), with the fitted divergence
// <t_arrest> = A (mu_c - tau_a/p_a)^-beta drawn up to mu_c and mu_c marked by a dashed line.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "reports/internal/figure_builders.h"

namespace flowarrest::reports::internal {

namespace {

struct Divergence {
  double mu_c, mu_c_error, beta, amplitude;
};

std::optional<Divergence> divergence_of(const FigureInput& in, const Boundary& b) {
  const CriticalRow* row = find_row(in.critical, b.mu_s, b.pressure, b.n);
  const auto beta = record_value(in, b, "t_arrest_exponent"), amplitude = record_value(in, b, "t_arrest_amplitude");
  if (!row || !beta || !amplitude) return std::nullopt;
  const CriticalCell& mu_c = cell(*row, "mu_c_fit");
  if (!mu_c.value) return std::nullopt;
  return Divergence{*mu_c.value, mu_c.error, *beta, *amplitude};
}

// The fitted law from the smallest fitted ratio to just short of mu_c, denser near mu_c.
std::string divergence_line(const Divergence& d, double low) {
  std::string data;
  const double span = d.mu_c - low;
  for (int k = 0; k <= 60; ++k) {
    const double distance = span * std::pow(1e-3, k / 60.0);
    data += fmt::format("{} {}\n", number(d.mu_c - distance), number(d.amplitude * std::pow(distance, -d.beta)));
  }
  return data;
}

}  // namespace

Figure arrest_time(const FigureInput& in) {
  const auto boundaries = boundaries_of(in.points);
  Plot plot;
  Figure figure;
  std::vector<std::string> terms, arrows;
  for (const auto& b : boundaries) {
    std::vector<std::pair<double, double>> xy;
    for (const auto& sp : in.points) {
      if (b.holds(sp.at) && sp.mean_t_arrest_tc && *sp.mean_t_arrest_tc > 0) {
        xy.emplace_back(sp.at.stress_ratio, *sp.mean_t_arrest_tc);
      }
    }
    if (xy.empty()) continue;
    std::sort(xy.begin(), xy.end());
    std::string data;
    for (const auto& [x, y] : xy) data += number(x) + " " + number(y) + "\n";
    terms.push_back(fmt::format("{} using 1:2 with points pt 7 ps 1.4 lc {} title {}", add_data(plot, std::move(data)),
                                b.colour, gnuplot_quote(b.label)));
    const auto d = divergence_of(in, b);
    if (!d) {
      figure.notes.push_back("arrest_time: no divergence fit at " + b.label);
      continue;
    }
    // The fit is over tau_a/p_a > 0; the line starts at its smallest such ratio.
    double low = d->mu_c / 2;
    for (const auto& [x, y] : xy) {
      if (x > 0 && x < d->mu_c) {
        low = x;
        break;
      }
    }
    const std::string fit_title = fmt::format("fit: mu_c = {}, beta = {:.3g}",
                                              d->mu_c_error > 0 ? with_error(d->mu_c, d->mu_c_error) : fmt::format("{:.4g}", d->mu_c),
                                              d->beta);
    terms.push_back(fmt::format("{} using 1:2 with lines lw 2 lc {} title {}", add_data(plot, divergence_line(*d, low)),
                                b.colour, gnuplot_quote(fit_title)));
    arrows.push_back(fmt::format("set arrow from {0}, graph 0 to {0}, graph 1 nohead dt 2 lw 1.5 lc {1}\n",
                                 number(d->mu_c), b.colour));
  }
  if (terms.empty()) return {.plot = std::nullopt, .why_not = "no arrested runs", .notes = {}};
  plot.script = frame("Mean arrest time, campaign " + in.campaign) +
                "set key inside top left\nset xlabel 'tau_a/p_a'\nset ylabel 'mean arrest time (t_c)'\nset logscale y\n"
                "set format y '%.0e'\n"
                "set offsets graph 0.05, graph 0.05, 0, 0\n";
  for (const auto& a : arrows) plot.script += a;
  plot.script += plot_command(terms);
  figure.plot = std::move(plot);
  return figure;
}

}  // namespace flowarrest::reports::internal
