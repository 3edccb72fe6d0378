#include "reports/path_transient.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "reports/critical_table.h"
#include "reports/internal/figure_support.h"
#include "reports/table_text.h"

namespace flowarrest::reports {

namespace {

double direction(double stress_ratio) { return stress_ratio < 0 ? -1.0 : 1.0; }

bool same_point(const TransientRun& a, const TransientRun& b) {
  return a.mu_s == b.mu_s && a.stress_ratio == b.stress_ratio;
}

}  // namespace

double TransientRun::backward_strain() const {
  double least = 0;
  for (const auto& p : points) least = std::min(least, p.strain);
  return -least;
}

std::optional<double> TransientRun::fabric_reversal_strain() const {
  double least = points.empty() ? 0 : points.front().strain;
  for (std::size_t k = 1; k < points.size(); ++k) {
    const TransientPoint &a = points[k - 1], &b = points[k];
    least = std::min({least, a.strain, b.strain});
    if (a.shear_fabric < 0 && b.shear_fabric >= 0) {
      const double at = a.strain + (b.strain - a.strain) * (-a.shear_fabric) / (b.shear_fabric - a.shear_fabric);
      return at - least;
    }
  }
  return std::nullopt;
}

std::vector<TransientRun> read_transients(const db::Store& store, std::int64_t campaign_id) {
  const auto runs = store.query(
      "SELECT r.id, r.mu_s, r.stress_ratio, r.seed, res.outcome FROM runs r JOIN results res ON res.run_id = r.id"
      " JOIN campaign_runs cr ON cr.run_id = r.id WHERE cr.campaign_id = ? AND r.status = 'done'"
      " ORDER BY r.mu_s, r.stress_ratio, r.seed",
      {std::to_string(campaign_id)});
  std::vector<TransientRun> out;
  for (const auto& row : runs.rows) {
    TransientRun run;
    run.mu_s = std::stod(row[1]), run.stress_ratio = std::stod(row[2]), run.seed = std::stoll(row[3]);
    run.outcome = row[4];
    const double s = direction(run.stress_ratio);
    const auto series = store.query(
        "SELECT time_tc, strain, sxy, p, Axy, phi FROM timeseries WHERE run_id = ? AND strain IS NOT NULL"
        " AND sxy IS NOT NULL AND Axy IS NOT NULL AND p > 0 ORDER BY time_tc",
        {row[0]});
    for (const auto& point : series.rows) {
      run.points.push_back({std::stod(point[0]), s * std::stod(point[1]), -s * std::stod(point[2]) / std::stod(point[3]),
                            -s * std::stod(point[4]), point[5].empty() ? 0.0 : std::stod(point[5])});
    }
    if (!run.points.empty()) out.push_back(std::move(run));
  }
  return out;
}

std::vector<TransientRow> build_transient_table(const std::vector<TransientRun>& runs) {
  std::vector<TransientRow> rows;
  for (std::size_t i = 0; i < runs.size();) {
    std::size_t j = i;
    while (j < runs.size() && same_point(runs[j], runs[i])) ++j;
    TransientRow row;
    row.mu_s = runs[i].mu_s, row.stress_ratio = runs[i].stress_ratio;
    std::vector<double> strains;
    for (std::size_t k = i; k < j; ++k) {
      ++row.runs;
      row.arrested += runs[k].outcome == "arrest";
      row.flowing += runs[k].outcome == "flow";
      if (const auto g = runs[k].fabric_reversal_strain()) strains.push_back(*g);
      row.backward_strain += runs[k].backward_strain() / static_cast<double>(j - i);
      row.final_stress_ratio += runs[k].points.back().stress_ratio / static_cast<double>(j - i);
      row.final_shear_fabric += runs[k].points.back().shear_fabric / static_cast<double>(j - i);
    }
    row.reversed = static_cast<int>(strains.size());
    if (!strains.empty()) {
      double mean = 0, ss = 0;
      for (const double g : strains) mean += g / static_cast<double>(strains.size());
      for (const double g : strains) ss += (g - mean) * (g - mean);
      row.reversal_strain = mean;
      if (strains.size() > 1) row.reversal_strain_sd = std::sqrt(ss / static_cast<double>(strains.size() - 1));
    }
    rows.push_back(row);
    i = j;
  }
  return rows;
}

std::string render_transient_markdown(const std::vector<TransientRow>& rows) {
  std::string out =
      "Each (mu_s, tau_a/p_a) of the runs started from their parents' final states: the outcomes; the strain the "
      "packing still sheared the old way before it turned (mean over the runs); how many runs' fabric turned to the "
      "new shear direction and after what strain from the packing's turning point (mean and standard deviation over "
      "those runs); and the stress ratio and fabric shear component at the end (both along the run's own shear).\n\n"
      "| mu_s | tau_a/p_a | runs | arrested | flowing | old-way strain | fabric turned | after strain | "
      "stress ratio at end | fabric shear at end |\n|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|\n";
  for (const auto& r : rows) {
    std::string strain = "never";
    if (r.reversal_strain) {
      strain = r.reversal_strain_sd ? fmt::format("{:.3g} (sd {:.2g})", *r.reversal_strain, *r.reversal_strain_sd)
                                    : fmt::format("{:.3g}", *r.reversal_strain);
    }
    out += fmt::format("| {:g} | {:g} | {} | {} | {} | {:.3g} | {} | {} | {:.3f} | {:.3f} |\n", r.mu_s, r.stress_ratio,
                       r.runs, r.arrested, r.flowing, r.backward_strain, r.reversed, strain, r.final_stress_ratio,
                       r.final_shear_fabric);
  }
  return out;
}

std::string render_transient_csv(const std::vector<TransientRow>& rows) {
  std::string out = "mu_s,stress_ratio,runs,arrested,flowing,backward_strain,fabric_turned,reversal_strain,"
                    "reversal_strain_sd,final_stress_ratio,final_shear_fabric\n";
  for (const auto& r : rows) {
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", full_precision(r.mu_s), full_precision(r.stress_ratio),
                       r.runs, r.arrested, r.flowing, full_precision(r.backward_strain), r.reversed,
                       full_precision_or_empty(r.reversal_strain),
                       full_precision_or_empty(r.reversal_strain_sd), full_precision(r.final_stress_ratio),
                       full_precision(r.final_shear_fabric));
  }
  return out;
}

Plot transient_plot(const std::vector<TransientRun>& runs, const std::string& title) {
  static const char* kColours[] = {"#c0392b", "#2471a3", "#27ae60", "#8e44ad", "#d68910", "#17a589", "#000000"};
  Plot plot;
  std::vector<std::string> stress, fabric, phi;
  int colour = -1;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const TransientRun& run = runs[k];
    const bool first_of_point = k == 0 || !same_point(run, runs[k - 1]);
    if (first_of_point) ++colour;
    std::string s, f, p;
    for (const auto& point : run.points) {
      s += fmt::format("{:.17g} {:.17g}\n", point.strain, point.stress_ratio);
      f += fmt::format("{:.17g} {:.17g}\n", point.strain, point.shear_fabric);
      p += fmt::format("{:.17g} {:.17g}\n", point.strain, point.phi);
    }
    const std::string key = first_of_point ? gnuplot_quote(fmt::format("mu_s = {:g}, tau_a/p_a = {:g}", run.mu_s, run.stress_ratio))
                                           : std::string("''");
    const std::string style = fmt::format("with lines lw 1.5 lc rgb '{}'", kColours[colour % std::size(kColours)]);
    stress.push_back(fmt::format("{} using 1:2 {} title {}", internal::add_data(plot, s), style, key));
    fabric.push_back(fmt::format("{} using 1:2 {} notitle", internal::add_data(plot, f), style));
    phi.push_back(fmt::format("{} using 1:2 {} notitle", internal::add_data(plot, p), style));
  }
  plot.script = "set multiplot layout 3,1 title " + gnuplot_quote(title) + "\n";
  plot.script += "set grid\nset key outside right\nset lmargin 12\nset rmargin 34\nset format x ''\n";
  plot.script += "set ylabel '-s_xy/p (along the shear)'\n";
  plot.script += stress.empty() ? internal::empty_panel("no run with a strain in its time series") : internal::plot_command(stress);
  plot.script += "unset label 1\nset ylabel '-A_xy (along the shear)'\n";
  plot.script += fabric.empty() ? internal::empty_panel("no run") : internal::plot_command(fabric);
  plot.script += "unset label 1\nset format x '% h'\nset xlabel 'shear strain since the start, along the shear'\nset ylabel 'phi'\n";
  plot.script += phi.empty() ? internal::empty_panel("no run") : internal::plot_command(phi);
  plot.script += "unset multiplot\n";
  plot.width = 1100, plot.height = 900;
  return plot;
}

}  // namespace flowarrest::reports
