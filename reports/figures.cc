#include "reports/figures.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <optional>

#include "reports/gnuplot.h"

namespace flowarrest::reports {

namespace fs = std::filesystem;

namespace {

std::size_t measured_index(const std::string& name) {
  const auto it = std::find(db::kMeasuredNames.begin(), db::kMeasuredNames.end(), name);
  if (it == db::kMeasuredNames.end()) throw std::logic_error("unknown measured name " + name);
  return static_cast<std::size_t>(it - db::kMeasuredNames.begin());
}

std::optional<double> measured(const std::vector<db::Measured>& m, const std::string& name) {
  const std::size_t k = measured_index(name);
  if (k >= m.size() || !std::isfinite(m[k].mean)) return std::nullopt;
  return m[k].mean;
}

std::string num(double v) { return fmt::format("{:.17g}", v); }
std::string short_num(double v) { return fmt::format("{:g}", v); }

std::string campaign_name(const db::Store& store, std::int64_t id) {
  for (const auto& name : store.campaign_names()) {
    if (store.find_campaign(name) == id) return name;
  }
  return std::to_string(id);
}

// arrest | flow | mixed for a point with done runs, from its outcome or, while some of its runs
// are pending, from the done runs' outcomes; empty when none is arrested or flowing.
std::string outcome_of(const db::StatePoint& sp) {
  if (sp.outcome == "arrest" || sp.outcome == "flow" || sp.outcome == "mixed") return sp.outcome;
  if (sp.arrested > 0 && sp.flowing > 0) return "mixed";
  if (sp.arrested > 0) return "arrest";
  if (sp.flowing > 0) return "flow";
  return "";
}

std::vector<double> mu_s_values(const std::vector<db::StatePoint>& points) {
  std::vector<double> values;
  for (const auto& sp : points) values.push_back(sp.at.mu_s);
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

// Common frame: white background, grid, key outside on the right, the campaign in the title.
std::string frame(const std::string& title) {
  return "set grid\nset key outside right top box opaque\nset title " + gnuplot_quote(title) + "\n";
}

std::string colour_key(std::size_t k, double mu_s) {
  return fmt::format("NaN with lines lw 3 lc {} title {}", k + 1, gnuplot_quote("mu_s = " + short_num(mu_s)));
}

// Fig. 2a; nullopt when no point has measured phi and mu.
std::optional<Plot> phase_diagram(const std::string& campaign, const std::vector<db::StatePoint>& points,
                                  std::vector<std::string>& notes) {
  const auto mu_s = mu_s_values(points);
  struct Style {
    const char* outcome;
    int pt;
  };
  const Style styles[] = {{"arrest", 6}, {"flow", 7}, {"mixed", 3}};
  Plot plot;
  std::vector<std::string> terms;
  bool any_flow = false, any_arrest = false;
  for (std::size_t k = 0; k < mu_s.size(); ++k) {
    for (const auto& style : styles) {
      std::string data;
      for (const auto& sp : points) {
        if (sp.at.mu_s != mu_s[k] || outcome_of(sp) != style.outcome) continue;
        const auto mu = measured(sp.measured, "mu"), phi = measured(sp.measured, "phi");
        if (!mu || !phi) continue;
        data += num(*mu) + " " + num(*phi) + "\n";
      }
      if (data.empty()) continue;
      any_flow = any_flow || std::string(style.outcome) != "arrest";
      any_arrest = any_arrest || std::string(style.outcome) != "flow";
      terms.push_back(fmt::format("'d{}.dat' using 1:2 with points pt {} ps 1.6 lw 1.5 lc {} notitle", plot.data.size(),
                                  style.pt, k + 1));
      plot.data.push_back(std::move(data));
    }
  }
  if (terms.empty()) return std::nullopt;
  for (std::size_t k = 0; k < mu_s.size(); ++k) terms.push_back(colour_key(k, mu_s[k]));
  terms.push_back("NaN with points pt 6 ps 1.6 lc rgb 'black' title 'arrest'");
  terms.push_back("NaN with points pt 7 ps 1.6 lc rgb 'black' title 'flow'");
  terms.push_back("NaN with points pt 3 ps 1.6 lc rgb 'black' title 'mixed'");
  std::string title = "Phase diagram, campaign " + campaign;
  if (!any_flow) {
    title += " (no flowing state points)";
    notes.push_back("phase_diagram: no flowing state points");
  }
  if (!any_arrest) {
    title += " (no arrested state points)";
    notes.push_back("phase_diagram: no arrested state points");
  }
  plot.script = frame(title) + "set xlabel 'mu = tau/p'\nset ylabel 'phi'\nset offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\nplot ";
  for (std::size_t k = 0; k < terms.size(); ++k) plot.script += (k ? ", \\\n  " : "") + terms[k];
  plot.script += "\n";
  return plot;
}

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
    if (!row[1].empty()) s.phi += num(t) + " " + row[1] + "\n";
    if (!row[2].empty() && std::stod(row[2]) > 0) s.gdot += num(t) + " " + row[2] + "\n";
  }
  return s;
}

// Fig. 1b at the first mu_s; nullopt (with the reason) when there is nothing to draw.
std::optional<Plot> timeseries(const db::Store& store, std::int64_t campaign_id, const std::string& campaign,
                               std::string& reason, std::vector<std::string>& notes) {
  const auto runs = store.runs(campaign_id, db::RunStatus::kDone);
  std::optional<double> first_mu_s;
  for (const auto& r : runs) first_mu_s = first_mu_s ? std::min(*first_mu_s, r.at.mu_s) : r.at.mu_s;
  if (!first_mu_s) {
    reason = "no done runs";
    return std::nullopt;
  }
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
  const std::string where = "mu_s = " + short_num(*first_mu_s);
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
        gnuplot_quote(fmt::format("{}, tau_a/p_a = {}, seed {}", kind, short_num(run->at.stress_ratio), run->at.seed));
    if (!s.gdot.empty()) {
      gdot_terms.push_back(fmt::format("'d{}.dat' using 1:2 with lines lw 2 lc rgb '{}' title {}", plot.data.size(),
                                       colour, title));
      plot.data.push_back(s.gdot);
    }
    if (!s.phi.empty()) {
      phi_terms.push_back(fmt::format("'d{}.dat' using 1:2 with lines lw 2 lc rgb '{}' title {}", plot.data.size(),
                                      colour, title));
      plot.data.push_back(s.phi);
    }
  };
  add(arrested, "arrested", "#c0392b");
  add(flowing, "flowing", "#2471a3");
  if (gdot_terms.empty() && phi_terms.empty()) {
    reason = missing.empty() ? "no time series" : missing.front();
    for (std::size_t k = 1; k < missing.size(); ++k) reason += "; " + missing[k];
    return std::nullopt;
  }
  std::string title = "Shear rate and packing fraction, campaign " + campaign + ", " + where;
  for (const auto& m : missing) {
    title += " (" + m + ")";
    notes.push_back("timeseries: " + m);
  }
  auto join = [](const std::vector<std::string>& terms) {
    std::string s;
    for (std::size_t k = 0; k < terms.size(); ++k) s += (k ? ", \\\n  " : "") + terms[k];
    return s;
  };
  plot.script = "set multiplot layout 2,1 title " + gnuplot_quote(title) + "\n";
  plot.script += "set grid\nset key top right box opaque\nset lmargin 12\n";
  plot.script += "set logscale y\nset format y '%.0e'\nset ylabel 'gdot (sqrt(k_n/m))'\nset format x ''\n";
  plot.script += gdot_terms.empty() ? "set label 1 'no positive shear rate' at graph 0.5, graph 0.5 center\nplot NaN notitle\n"
                                    : "plot " + join(gdot_terms) + "\n";
  plot.script += "unset label 1\nunset logscale y\nset format y '% h'\nset format x '% h'\nset key bottom right\nset xlabel 't / t_c'\nset ylabel 'phi'\n";
  plot.script += phi_terms.empty() ? "plot NaN notitle\n" : "plot " + join(phi_terms) + "\n";
  plot.script += "unset multiplot\n";
  return plot;
}

// Mean arrest time vs tau_a/p_a per mu_s; nullopt when no point has an arrested run.
std::optional<Plot> arrest_time(const std::string& campaign, const std::vector<db::StatePoint>& points) {
  const auto mu_s = mu_s_values(points);
  Plot plot;
  std::vector<std::string> terms;
  for (std::size_t k = 0; k < mu_s.size(); ++k) {
    std::vector<std::pair<double, double>> xy;
    for (const auto& sp : points) {
      if (sp.at.mu_s == mu_s[k] && sp.mean_t_arrest_tc && *sp.mean_t_arrest_tc > 0) {
        xy.emplace_back(sp.at.stress_ratio, *sp.mean_t_arrest_tc);
      }
    }
    if (xy.empty()) continue;
    std::sort(xy.begin(), xy.end());
    std::string data;
    for (const auto& [x, y] : xy) data += num(x) + " " + num(y) + "\n";
    terms.push_back(fmt::format("'d{}.dat' using 1:2 with linespoints pt 7 ps 1.4 lw 2 lc {} title {}",
                                plot.data.size(), k + 1, gnuplot_quote("mu_s = " + short_num(mu_s[k]))));
    plot.data.push_back(std::move(data));
  }
  if (terms.empty()) return std::nullopt;
  plot.script = frame("Mean arrest time, campaign " + campaign) +
                "set xlabel 'tau_a/p_a'\nset ylabel 'mean arrest time (t_c)'\nset logscale y\n"
                "set offsets graph 0.05, graph 0.05, 0, 0\nplot ";
  for (std::size_t k = 0; k < terms.size(); ++k) plot.script += (k ? ", \\\n  " : "") + terms[k];
  plot.script += "\n";
  return plot;
}

}  // namespace

FiguresSummary write_figures(const db::Store& store, std::int64_t campaign_id, const fs::path& out_dir) {
  const std::string campaign = campaign_name(store, campaign_id);
  const auto all_points = store.state_points(campaign_id);
  if (all_points.empty()) {
    throw ReportDataError(fmt::format("campaign '{}' has no state points: nothing to plot", campaign));
  }
  std::vector<db::StatePoint> points;
  for (const auto& sp : all_points) {
    if (sp.done > 0) points.push_back(sp);
  }
  if (points.empty()) throw ReportDataError(fmt::format("campaign '{}' has no done runs: nothing to plot", campaign));
  fs::create_directories(out_dir);

  FiguresSummary summary;
  auto draw = [&](const std::string& name, const std::optional<Plot>& plot, const std::string& reason) {
    if (!plot) {
      summary.skipped.push_back({name, reason});
      return;
    }
    for (auto& path : render(*plot, out_dir, name)) summary.written.push_back(std::move(path));
  };
  draw("phase_diagram", phase_diagram(campaign, points, summary.notes),
       "no state point with measured phi and mu");
  std::string reason;
  const auto series = timeseries(store, campaign_id, campaign, reason, summary.notes);
  draw("timeseries", series, reason);
  draw("arrest_time", arrest_time(campaign, points), "no arrested runs");
  return summary;
}

}  // namespace flowarrest::reports
