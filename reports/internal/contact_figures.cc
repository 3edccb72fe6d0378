// Fig. 4: the coordination number Z (a) and the fabric anisotropy per contact a^c/Z (b)
// against mu for every steady state, and both shifted and normalised by the boundary's
// critical values (c, d; the paper's insets). Panel (b) is log-log with the flowing states'
// fitted a^c/Z ~ mu^xi and a guide of slope one through the arrested states.
#include <cmath>
#include <fmt/format.h>

#include "reports/internal/figure_builders.h"
#include "reports/internal/scaling_panel.h"

namespace flowarrest::reports::internal {

namespace {

std::optional<double> anisotropy_per_contact(const db::StatePoint& sp) {
  const auto ac = measured(sp.measured, "ac"), z = measured(sp.measured, "Z");
  if (!ac || !z || !(z->mean > 0)) return std::nullopt;
  return ac->mean / z->mean;
}

// y = c mu through the arrested states (c their geometric mean of y / mu), as a data block.
std::optional<std::string> slope_one_guide(Plot& plot, const FigureInput& in) {
  double log_sum = 0, low = 0, high = 0;
  int count = 0;
  for (const auto& sp : in.points) {
    const auto mu = measured(sp.measured, "mu");
    const auto y = anisotropy_per_contact(sp);
    if (outcome_of(sp) != "arrest" || !mu || !y || !(mu->mean > 0) || !(*y > 0)) continue;
    log_sum += std::log(*y / mu->mean);
    low = count ? std::min(low, mu->mean) : mu->mean;
    high = count ? std::max(high, mu->mean) : mu->mean;
    ++count;
  }
  if (count == 0 || !(high > low)) return std::nullopt;
  const double c = std::exp(log_sum / count);
  const std::string data = fmt::format("{} {}\n{} {}\n", number(low), number(c * low), number(high), number(c * high));
  return fmt::format("{} using 1:2 with lines dt 3 lw 2 lc rgb 'black' title 'slope 1'", add_data(plot, data));
}

// A normalised panel's points: ((mu - mu_c)/mu_c, (q - q_c)/q_c) where both are bracketed.
Scatter normalised(Plot& plot, const FigureInput& in, const std::vector<Boundary>& boundaries, const std::string& critical,
                   const std::function<std::optional<db::Measured>(const db::StatePoint&)>& quantity) {
  return outcome_scatter(plot, boundaries, in.points, [&](const db::StatePoint& sp) -> std::optional<PointXY> {
    const auto mu = measured(sp.measured, "mu");
    const auto q = quantity(sp);
    const auto mu_c = critical_value(in, sp.at, "mu_c"), q_c = critical_value(in, sp.at, critical);
    if (!mu || !q || !mu_c || !q_c || !(*mu_c > 0) || !(*q_c > 0)) return std::nullopt;
    return PointXY{(mu->mean - *mu_c) / *mu_c, (q->mean - *q_c) / *q_c, mu->error / *mu_c, q->error / *q_c};
  }, false);
}

std::string panel(const std::vector<std::string>& terms, const std::string& settings, const char* empty_message) {
  if (terms.empty()) {
    return settings + empty_panel(empty_message);
  }
  return settings + plot_command(terms);
}

}  // namespace

Figure contact_structure(const FigureInput& in) {
  const auto boundaries = boundaries_of(in.points);
  Plot plot;
  plot.width = 1200;
  plot.height = 1000;
  const Scatter z = outcome_scatter(plot, boundaries, in.points, [](const db::StatePoint& sp) -> std::optional<PointXY> {
    const auto mu = measured(sp.measured, "mu"), z = measured(sp.measured, "Z");
    if (!mu || !z) return std::nullopt;
    return PointXY{mu->mean, z->mean, mu->error, z->error};
  }, true);
  const Scatter fabric = outcome_scatter(plot, boundaries, in.points, [](const db::StatePoint& sp) -> std::optional<PointXY> {
    const auto mu = measured(sp.measured, "mu");
    const auto y = anisotropy_per_contact(sp);
    if (!mu || !y || !(mu->mean > 0) || !(*y > 0)) return std::nullopt;
    return PointXY{mu->mean, *y, 0, 0};
  }, false);
  if (z.points == 0 && fabric.points == 0) {
    return {.plot = std::nullopt, .why_not = "no state point with measured Z, a^c and mu", .notes = {}};
  }
  Figure figure;
  std::vector<std::string> fabric_terms = fabric.terms;
  const ScalingPanel xi = scaling_panel(plot, in, boundaries, &FlowScaling::xi, "xi", false);
  for (const auto& t : xi.terms) fabric_terms.push_back(t);
  for (const auto& u : xi.unfitted) figure.notes.push_back("contact_structure (a^c/Z ~ mu^xi): " + u);
  if (const auto guide = slope_one_guide(plot, in)) fabric_terms.push_back(*guide);
  const Scatter z_norm = normalised(plot, in, boundaries, "Z_c", [](const db::StatePoint& sp) { return measured(sp.measured, "Z"); });
  const Scatter ac_norm = normalised(plot, in, boundaries, "ac_c", [](const db::StatePoint& sp) { return measured(sp.measured, "ac"); });
  if (z_norm.points == 0) figure.notes.push_back("contact_structure: no boundary with bracketed mu_c and Z_c to normalise by");
  if (ac_norm.points == 0) figure.notes.push_back("contact_structure: no boundary with bracketed mu_c and a^c_c to normalise by");

  std::vector<std::string> z_terms = z.terms;
  for (auto& k : colour_keys(boundaries)) z_terms.push_back(std::move(k));
  for (auto& k : outcome_keys()) z_terms.push_back(std::move(k));
  const std::string linear = "unset logscale\nset format x '% h'\nset format y '% h'\n";
  plot.script = "set multiplot layout 2,2 title " +
                gnuplot_quote("Contacts and fabric of the steady states, campaign " + in.campaign) + "\n" +
                "set grid\nset key top right box opaque\nset offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n" +
                panel(z_terms, linear + "set title '(a)'\nset xlabel 'mu'\nset ylabel 'Z'\n", "no points") +
                panel(fabric_terms,
                      "set title '(b)'\nset logscale xy\nset format x '%.0e'\nset format y '%.0e'\nset key top left\n"
                      "set xlabel 'mu'\nset ylabel 'a^c / Z'\n",
                      "no points") +
                panel(z_norm.terms,
                      linear + "set title '(c)'\nunset key\nset xzeroaxis lt -1 dt 2\nset yzeroaxis lt -1 dt 2\n"
                               "set xlabel '(mu - mu_c) / mu_c'\nset ylabel '(Z - Z_c) / Z_c'\n",
                      "no bracketed mu_c and Z_c") +
                panel(ac_norm.terms,
                      "set title '(d)'\nset xlabel '(mu - mu_c) / mu_c'\nset ylabel '(a^c - a^c_c) / a^c_c'\n",
                      "no bracketed mu_c and a^c_c") +
                "unset multiplot\n";
  figure.plot = std::move(plot);
  return figure;
}

}  // namespace flowarrest::reports::internal
