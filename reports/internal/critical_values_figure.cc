// Fig. 5: the critical values mu_c, phi_c, Z_c and a^c_c against mu_s with their error bars;
// phi_J and Z_J marked with crosses, the arrest-time fit of mu_c with open squares. One colour
// per (p_a, N). mu_s is on a log axis when the positive values span a decade or more; mu_s = 0
// then sits a decade left of the smallest, labelled 0, as in the paper.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <set>

#include "reports/internal/figure_builders.h"

namespace flowarrest::reports::internal {

namespace {

struct MuSAxis {
  bool log = false;
  double zero_at = 0;  // where mu_s = 0 is drawn on a log axis
  double x(double mu_s) const { return log && mu_s <= 0 ? zero_at : mu_s; }
  std::string settings() const {
    if (!log) return "unset logscale x\nset xlabel 'mu_s'\nset offsets graph 0.08, graph 0.08, graph 0.1, graph 0.1\n";
    return fmt::format(
        "set logscale x\nset xlabel 'mu_s'\nset xtics add ('0' {})\nset offsets graph 0.08, graph 0.08, graph 0.1, graph 0.1\n",
        number(zero_at));
  }
};

MuSAxis mu_s_axis(const std::vector<CriticalRow>& rows) {
  std::set<double> positive;
  for (const auto& r : rows) {
    if (r.mu_s > 0) positive.insert(r.mu_s);
  }
  MuSAxis axis;
  if (positive.size() >= 2 && *positive.rbegin() / *positive.begin() >= 10) {
    axis.log = true;
    axis.zero_at = *positive.begin() / 10;
  }
  return axis;
}

struct Series {
  double pressure;
  std::int64_t n;
  int colour;
  std::string label;
};

std::vector<Series> series_of(const std::vector<CriticalRow>& rows) {
  std::set<std::pair<double, std::int64_t>> keys;
  for (const auto& r : rows) keys.insert({r.pressure, r.n});
  std::vector<Series> out;
  for (const auto& [p, n] : keys) {
    out.push_back({p, n, static_cast<int>(out.size()) + 1, fmt::format("p_a = {:g}, N = {}", p, n)});
  }
  return out;
}

struct Panel {
  std::vector<std::string> terms;
  int points = 0;
};

// The record's bracketed values per series, as points with error bars of the given style.
void add_quantity(Panel& panel, Plot& plot, const std::vector<CriticalRow>& rows, const std::vector<Series>& series,
                  const MuSAxis& axis, const std::string& record, const std::string& style, const std::string& key,
                  std::vector<std::string>& unbracketed) {
  for (const auto& s : series) {
    std::string data;
    for (const auto& row : rows) {
      if (row.pressure != s.pressure || row.n != s.n) continue;
      const CriticalCell& c = cell(row, record);
      if (!c.value) {
        if (c.present) unbracketed.push_back(fmt::format("{} at mu_s = {:g}", record, row.mu_s));
        continue;
      }
      data += fmt::format("{} {} {}\n", number(axis.x(row.mu_s)), number(*c.value), number(c.error));
      ++panel.points;
    }
    if (data.empty()) continue;
    const std::string title = series.size() > 1 ? key + ", " + s.label : key;
    panel.terms.push_back(fmt::format("{} using 1:2:3 with yerrorbars {} lc {} title {}", add_data(plot, std::move(data)),
                                      style, s.colour, gnuplot_quote(title)));
  }
}

std::string draw(const Panel& panel, const std::string& settings) {
  if (panel.terms.empty()) {
    return settings + empty_panel("no bracketed values");
  }
  return settings + plot_command(panel.terms);
}

}  // namespace

Figure critical_values(const FigureInput& in) {
  const auto& rows = in.critical.rows;
  std::set<double> mu_s;
  for (const auto& r : rows) mu_s.insert(r.mu_s);
  if (rows.empty()) return {.plot = std::nullopt, .why_not = "no critical values yet", .notes = {}};
  if (mu_s.size() < 2) {
    return {.plot = std::nullopt,
            .why_not = fmt::format("one mu_s only ({:g}): critical values against mu_s need two or more", *mu_s.begin()),
            .notes = {}};
  }
  const MuSAxis axis = mu_s_axis(rows);
  const auto series = series_of(rows);
  Plot plot;
  plot.width = 1200;
  plot.height = 1000;
  std::vector<std::string> unbracketed;
  Panel mu, phi, z, ac;
  const std::string filled = "pt 7 ps 1.5 lw 1.5", cross = "pt 2 ps 2 lw 2", square = "pt 4 ps 1.5 lw 1.5";
  add_quantity(mu, plot, rows, series, axis, "mu_c", filled, "mu_c (bracket)", unbracketed);
  add_quantity(mu, plot, rows, series, axis, "mu_c_fit", square, "mu_c (arrest-time fit)", unbracketed);
  add_quantity(phi, plot, rows, series, axis, "phi_c", filled, "phi_c", unbracketed);
  add_quantity(phi, plot, rows, series, axis, "phi_J", cross, "phi_J", unbracketed);
  add_quantity(z, plot, rows, series, axis, "Z_c", filled, "Z_c", unbracketed);
  add_quantity(z, plot, rows, series, axis, "Z_J", cross, "Z_J", unbracketed);
  add_quantity(ac, plot, rows, series, axis, "ac_c", filled, "a^c_c", unbracketed);
  if (mu.points + phi.points + z.points + ac.points == 0) {
    return {.plot = std::nullopt, .why_not = "no bracketed critical value at any mu_s", .notes = {}};
  }
  Figure figure;
  if (!unbracketed.empty()) {
    std::string list;
    for (const auto& u : unbracketed) list += (list.empty() ? "" : ", ") + u;
    figure.notes.push_back("critical_values: not drawn, unbracketed or not fitted: " + list);
  }
  const std::string common = axis.settings();
  plot.script = "set multiplot layout 2,2 title " + gnuplot_quote("Critical values against friction, campaign " + in.campaign) +
                "\nset grid\nset key top left box opaque\n" +
                draw(mu, common + "set title '(a)'\nset ylabel 'mu_c'\n") +
                draw(phi, common + "set title '(b)'\nset key top right\nset ylabel 'phi_c, phi_J'\n") +
                draw(z, common + "set title '(c)'\nset ylabel 'Z_c, Z_J'\n") +
                draw(ac, common + "set title '(d)'\nset key top left\nset ylabel 'a^c_c'\n") +
                "unset multiplot\n";
  figure.plot = std::move(plot);
  return figure;
}

}  // namespace flowarrest::reports::internal
