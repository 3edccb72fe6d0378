#include "reports/hysteresis_table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "reports/critical_table.h"
#include "reports/internal/figure_support.h"
#include "reports/table_text.h"

namespace flowarrest::reports {

namespace {

// The mu_c rows of a campaign's estimates, the chosen estimator's.
std::vector<std::pair<EstimatesRow, Estimate>> mu_c_of(const std::vector<db::CriticalValueRecord>& records,
                                                       std::size_t estimator) {
  std::vector<std::pair<EstimatesRow, Estimate>> out;
  for (const auto& row : build_estimates_table(records).rows) {
    if (row.quantity == "mu_c") out.emplace_back(row, row.estimates.at(estimator));
  }
  return out;
}

void fill_difference(HysteresisRow& row) {
  if (!row.stop.value || !row.start.value) return;
  if (!std::isfinite(row.stop.error) || !std::isfinite(row.start.error)) return;
  row.difference = *row.start.value - *row.stop.value;
  row.error = std::hypot(row.start.error, row.stop.error);
  row.low95 = *row.difference - 1.96 * *row.error;
  row.high95 = *row.difference + 1.96 * *row.error;
}


std::string csv_estimate(const Estimate& e) {
  return fmt::format("{},{},{},{}", full_precision_or_empty(e.value), e.value ? full_precision(e.error) : std::string(),
                     full_precision_or_empty(e.low95), full_precision_or_empty(e.high95));
}

}  // namespace

HysteresisTable build_hysteresis_table(const std::vector<db::CriticalValueRecord>& stop,
                                       const std::vector<db::CriticalValueRecord>& start, const std::string& estimate) {
  HysteresisTable table;
  table.estimate = parse_estimator(estimate);
  const auto index = static_cast<std::size_t>(
      std::find(kEstimators.begin(), kEstimators.end(), table.estimate) - kEstimators.begin());
  const auto starts = mu_c_of(start, index);
  for (const auto& [stop_row, stop_estimate] : mu_c_of(stop, index)) {
    for (const auto& [start_row, start_estimate] : starts) {
      if (start_row.mu_s != stop_row.mu_s || start_row.pressure != stop_row.pressure || start_row.n != stop_row.n) {
        continue;
      }
      HysteresisRow row{stop_row.mu_s, stop_row.pressure, stop_row.n, stop_estimate, start_estimate, {}, {}, {}, {}};
      fill_difference(row);
      table.rows.push_back(row);
    }
  }
  if (table.rows.empty()) {
    throw std::invalid_argument("the two campaigns share no boundary (mu_s, p_a, N): nothing to compare");
  }
  return table;
}

std::string render_hysteresis_markdown(const HysteresisTable& t) {
  std::string out = fmt::format(
      "mu_stop (the flow from a dilute gas stops) and mu_start (an arrested packing loaded from rest flows), "
      "{} estimates with their 95% intervals, and mu_start - mu_stop (the two 68% half-widths in quadrature; "
      "95%: 1.96 of that).\n\n"
      "| mu_s | p_a | N | mu_stop | 95% | mu_start | 95% | mu_start - mu_stop | 95% |\n"
      "|---:|---:|---:|---|---|---|---|---|---|\n",
      t.estimate);
  for (const auto& r : t.rows) {
    const std::string difference = r.difference ? with_error(*r.difference, *r.error) : "not measured";
    const std::string interval = r.difference ? fmt::format("[{:.4g}, {:.4g}]", *r.low95, *r.high95) : "";
    out += fmt::format("| {:g} | {:g} | {} | {} | {} | {} | {} | {} | {} |\n", r.mu_s, r.pressure, r.n,
                       estimate_text(r.stop), interval_text(r.stop), estimate_text(r.start), interval_text(r.start),
                       difference, interval);
  }
  return out;
}

std::string render_hysteresis_csv(const HysteresisTable& t) {
  std::string out =
      "mu_s,p_a,N,mu_stop,mu_stop_err,mu_stop_low95,mu_stop_high95,mu_start,mu_start_err,mu_start_low95,"
      "mu_start_high95,difference,difference_err,difference_low95,difference_high95\n";
  for (const auto& r : t.rows) {
    out += fmt::format("{},{},{},{},{},{},{},{},{}\n", full_precision(r.mu_s), full_precision(r.pressure), r.n,
                       csv_estimate(r.stop), csv_estimate(r.start), full_precision_or_empty(r.difference), full_precision_or_empty(r.error),
                       full_precision_or_empty(r.low95), full_precision_or_empty(r.high95));
  }
  return out;
}

Plot hysteresis_plot(const HysteresisTable& t) {
  Plot plot;
  std::vector<std::string> terms;
  const struct {
    const char* name;
    Estimate HysteresisRow::*estimate;
    double shift;
    int shape;
    const char* colour;
  } kinds[] = {{"mu_stop (from a dilute gas)", &HysteresisRow::stop, -0.004, 7, "#c0392b"},
               {"mu_start (arrested, loaded from rest)", &HysteresisRow::start, 0.004, 9, "#2471a3"}};
  for (const auto& kind : kinds) {
    std::string rows;
    for (const auto& r : t.rows) {
      const Estimate& e = r.*kind.estimate;
      if (!e.value) continue;
      // The 95% interval when the estimator gives one, else 1.96 of the 68% half-width.
      const double low = e.low95.value_or(*e.value - 1.96 * e.error), high = e.high95.value_or(*e.value + 1.96 * e.error);
      rows += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", r.mu_s + kind.shift, *e.value, low, high);
    }
    if (rows.empty()) continue;
    terms.push_back(fmt::format("{} using 1:2:3:4 with yerrorbars pt {} ps 1.5 lw 1.5 lc rgb '{}' title {}",
                                internal::add_data(plot, rows), kind.shape, kind.colour, gnuplot_quote(kind.name)));
  }
  plot.script = "set title " + gnuplot_quote("mu_stop and mu_start against mu_s, " + t.estimate + " estimates, 95%") + "\n";
  plot.script += "set grid\nset key top left box opaque\nset xlabel 'mu_s'\nset ylabel 'mu'\nset offsets 0.05, 0.05, 0, 0\n";
  plot.script += terms.empty() ? internal::empty_panel("neither mu_stop nor mu_start measured") : internal::plot_command(terms);
  return plot;
}

}  // namespace flowarrest::reports
