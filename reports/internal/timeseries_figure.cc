// Fig. 1b: gdot(t) (log) and phi(t) of one arrested and one flowing run at the first mu_s,
// the ones nearest the flow-arrest bracket.
#include <algorithm>
#include <fmt/format.h>

#include "reports/internal/figure_builders.h"

namespace flowarrest::reports::internal {

namespace {

struct Series {
  std::string gdot, phi;  // "t value" lines; gdot only where positive (log axis)
};

Series read_series(const db::Store& store, std::int64_t run_id) {
  const auto table = store.query("SELECT time_tc, phi, gdot FROM timeseries WHERE run_id = ? ORDER BY time_tc",
                                 {std::to_string(run_id)});
  Series s;
  for (const auto& row : table.rows) {
    if (row.size() < 3 || row[0].empty()) continue;
    const double t = std::stod(row[0]);
    if (!row[1].empty()) s.phi += number(t) + " " + row[1] + "\n";
    if (!row[2].empty() && std::stod(row[2]) > 0) s.gdot += number(t) + " " + row[2] + "\n";
  }
  return s;
}

}  // namespace

Figure timeseries(const FigureInput& in) {
  const db::Store& store = in.store;
  Figure figure;
  const auto runs = store.runs(in.campaign_id, db::RunStatus::kDone);
  std::optional<double> first_mu_s;
  for (const auto& r : runs) first_mu_s = first_mu_s ? std::min(*first_mu_s, r.at.mu_s) : r.at.mu_s;
  if (!first_mu_s) return {.plot = std::nullopt, .why_not = "no done runs", .notes = {}};
  // Nearest the bracket: the arrested run at the highest tau_a/p_a, the flowing one at the
  // lowest (ties: the first run).
  std::optional<db::RunRecord> arrested, flowing;
  for (const auto& r : runs) {
    if (r.at.mu_s != *first_mu_s) continue;
    const auto result = store.result(r.id);
    if (!result) continue;
    if (result->outcome == "arrest" && (!arrested || r.at.stress_ratio > arrested->at.stress_ratio)) arrested = r;
    if (result->outcome == "flow" && (!flowing || r.at.stress_ratio < flowing->at.stress_ratio)) flowing = r;
  }
  const std::string where = "mu_s = " + short_number(*first_mu_s);
  Plot plot;
  std::vector<std::string> gdot_terms, phi_terms;
  std::vector<std::string> missing;
  auto add = [&](const std::optional<db::RunRecord>& run, const char* kind, const char* colour) {
    if (!run) {
      missing.push_back(fmt::format("no {} run at {}", kind, where));
      return;
    }
    const Series s = read_series(store, run->id);
    if (s.phi.empty() && s.gdot.empty()) {
      missing.push_back(fmt::format("the {} run at {} has no time series", kind, where));
      return;
    }
    const std::string title =
        gnuplot_quote(fmt::format("{}, tau_a/p_a = {}, seed {}", kind, short_number(run->at.stress_ratio), run->at.seed));
    if (!s.gdot.empty()) {
      gdot_terms.push_back(
          fmt::format("{} using 1:2 with lines lw 2 lc rgb '{}' title {}", add_data(plot, s.gdot), colour, title));
    }
    if (!s.phi.empty()) {
      phi_terms.push_back(
          fmt::format("{} using 1:2 with lines lw 2 lc rgb '{}' title {}", add_data(plot, s.phi), colour, title));
    }
  };
  add(arrested, "arrested", "#c0392b");
  add(flowing, "flowing", "#2471a3");
  if (gdot_terms.empty() && phi_terms.empty()) {
    figure.why_not = missing.empty() ? "no time series" : missing.front();
    for (std::size_t k = 1; k < missing.size(); ++k) figure.why_not += "; " + missing[k];
    return figure;
  }
  std::string title = "Shear rate and packing fraction, campaign " + in.campaign + ", " + where;
  for (const auto& m : missing) {
    title += " (" + m + ")";
    figure.notes.push_back("timeseries: " + m);
  }
  plot.script = "set multiplot layout 2,1 title " + gnuplot_quote(title) + "\n";
  plot.script += "set grid\nset key top right box opaque\nset lmargin 12\n";
  plot.script += "set logscale y\nset format y '%.0e'\nset ylabel 'gdot (sqrt(k_n/m))'\nset format x ''\n";
  plot.script += gdot_terms.empty() ? empty_panel("no positive shear rate")
                                    : plot_command(gdot_terms);
  plot.script += "unset label 1\nunset logscale y\nset format y '% h'\nset format x '% h'\nset key bottom right\nset xlabel 't / t_c'\nset ylabel 'phi'\n";
  plot.script += phi_terms.empty() ? empty_panel("no packing fraction") : plot_command(phi_terms);
  plot.script += "unset multiplot\n";
  figure.plot = std::move(plot);
  return figure;
}

}  // namespace flowarrest::reports::internal
