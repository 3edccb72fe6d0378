#include "reports/finite_size_table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "reports/critical_table.h"
#include "reports/estimates_table.h"
#include "reports/table_text.h"

namespace flowarrest::reports {

namespace {

bool same(double a, double b) { return std::fabs(a - b) <= 1e-12 * std::max(1.0, std::fabs(b)); }

bool wanted(const db::CriticalValueRecord& r, const FiniteSizeRequest& q) {
  return r.method == q.estimate && same(r.mu_s, q.mu_s) && (!q.pressure || same(r.pressure, *q.pressure));
}

// The one p_a of the boundaries at mu_s, or the requested one; refuses several.
void check_pressures(const std::vector<SizeSource>& sources, const FiniteSizeRequest& q) {
  std::set<double> pressures;
  for (const auto& s : sources) {
    for (const auto& r : s.records) {
      if (wanted(r, q)) pressures.insert(r.pressure);
    }
  }
  if (pressures.empty()) {
    throw std::invalid_argument(fmt::format("no {} estimates at mu_s = {:g}{} in the campaigns given", q.estimate, q.mu_s,
                                            q.pressure ? fmt::format(", p_a = {:g}", *q.pressure) : ""));
  }
  if (pressures.size() > 1) {
    throw std::invalid_argument(
        fmt::format("the boundaries at mu_s = {:g} lie at {} pressures; choose one with --pressure", q.mu_s, pressures.size()));
  }
}

FiniteSizeRow row_of(const std::vector<SizeSource>& sources, const FiniteSizeRequest& q, const std::string& quantity) {
  FiniteSizeRow row;
  row.quantity = quantity;
  for (const auto& s : sources) {
    for (const auto& r : s.records) {
      if (!wanted(r, q) || r.name != quantity) continue;
      if (!r.value || !(r.error > 0) || !std::isfinite(r.error)) {
        row.notes.push_back(fmt::format("{} at N = {} ({}): {}, left out", quantity, r.n, s.campaign,
                                        r.value ? "no finite error" : (r.bound.empty() ? "no estimate" : r.bound)));
        continue;
      }
      row.points.push_back({s.campaign, r.n, r.pressure, *r.value, r.error, r.low95, r.high95});
    }
  }
  std::stable_sort(row.points.begin(), row.points.end(),
                   [](const SizeValue& a, const SizeValue& b) { return a.n < b.n; });
  std::vector<analysis::SizePoint> points;
  for (const auto& p : row.points) points.push_back({double(p.n), p.value, p.error});
  row.fit = analysis::fit_finite_size(points, q.settings);
  if (!row.fit.has_value()) {
    row.notes.push_back(fmt::format("{}: {} distinct N, {} needed for the limit", quantity, row.fit.sizes,
                                    q.settings.exponent ? 2 : 3));
  }
  return row;
}

std::string number(double v) { return std::isfinite(v) ? fmt::format("{:.4f}", v) : (v > 0 ? "+inf" : "-inf"); }

std::string interval_text(const analysis::Interval& i) { return fmt::format("[{}, {}]", number(i.low), number(i.high)); }

std::string exponent_text(const FiniteSizeTable& t, const analysis::FiniteSizeEstimate& e) {
  if (e.exponent_fixed) return fmt::format("{:.3g} (fixed)", e.exponent);
  return fmt::format("{:.3g} (fitted in [{:g}, {:g}])", e.exponent, t.request.settings.min_exponent,
                     t.request.settings.max_exponent);
}

}  // namespace

FiniteSizeTable build_finite_size_table(const std::vector<SizeSource>& sources, const FiniteSizeRequest& request) {
  parse_estimator(request.estimate);
  check_pressures(sources, request);
  FiniteSizeTable table{request, {}};
  for (const auto& quantity : request.quantities) table.rows.push_back(row_of(sources, request, quantity));
  return table;
}

std::string render_finite_size_markdown(const FiniteSizeTable& t) {
  std::string md = fmt::format(
      "Finite-size table at mu_s = {:g} ({} estimates): each size's value with its 95% interval, and the limit of "
      "y(N) = y_inf + a N^-g by weighted least squares with its profile-likelihood interval "
      "(docs/critical-values.md, section 8).\n\n",
      t.request.mu_s, t.request.estimate);
  for (const auto& row : t.rows) {
    md += fmt::format("### {}\n\n| N | campaign | p_a | {} | 95% interval |\n|---|---|---|---|---|\n", row.quantity,
                      row.quantity);
    for (const auto& p : row.points) {
      const std::string interval =
          p.low95 && p.high95 ? fmt::format("[{}, {}]", number(*p.low95), number(*p.high95)) : "-";
      md += fmt::format("| {} | {} | {:g} | {} | {} |\n", p.n, markdown_escape(p.campaign), p.pressure,
                        with_error(p.value, p.error), interval);
    }
    if (row.fit.has_value()) {
      const auto& e = row.fit;
      md += fmt::format("| inf | limit | | {} | {} |\n\n", number(e.limit), interval_text(e.interval95));
      md += fmt::format("Fit: y_inf = {}, 68% {}, 95% {}; a = {:.4g}, g = {}; chi^2 = {:.3g} with {} degrees of "
                        "freedom over {} sizes.\n\n",
                        number(e.limit), interval_text(e.interval68), interval_text(e.interval95), e.amplitude,
                        exponent_text(t, e), e.chi_squared, e.degrees_of_freedom, e.sizes);
    } else {
      md += "\n";
    }
    for (const auto& note : row.notes) md += "- " + note + "\n";
    if (!row.notes.empty()) md += "\n";
  }
  return md;
}

std::string render_finite_size_csv(const FiniteSizeTable& t) {
  std::string csv = "quantity,campaign,N,p_a,value,error,low95,high95\n";
  for (const auto& row : t.rows) {
    for (const auto& p : row.points) {
      csv += fmt::format("{},{},{},{},{},{},{},{}\n", row.quantity, csv_field(p.campaign), p.n, full_precision(p.pressure),
                         full_precision(p.value), full_precision(p.error), full_precision_or_empty(p.low95), full_precision_or_empty(p.high95));
    }
    if (row.fit.has_value()) {
      const auto& e = row.fit;
      csv += fmt::format("{},limit,inf,,{},{},{},{}\n", row.quantity, full_precision(e.limit),
                         full_precision(e.interval68.half_width()), full_precision(e.interval95.low),
                         full_precision(e.interval95.high));
    }
  }
  return csv;
}

std::optional<Plot> finite_size_plot(const FiniteSizeTable& t, const FiniteSizeRow& row) {
  if (!row.fit.has_value()) return std::nullopt;
  const auto& e = row.fit;
  auto x_of = [&](double n) { return std::pow(n, -e.exponent); };
  Plot plot;
  std::string points;
  double x_max = 0;
  for (const auto& p : row.points) {
    const double low = p.low95 ? *p.low95 : p.value - 1.96 * p.error, high = p.high95 ? *p.high95 : p.value + 1.96 * p.error;
    points += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", x_of(double(p.n)), p.value, low, high);
    x_max = std::max(x_max, x_of(double(p.n)));
  }
  plot.data.push_back(points);
  const double low = std::isfinite(e.interval95.low) ? e.interval95.low : e.limit;
  const double high = std::isfinite(e.interval95.high) ? e.interval95.high : e.limit;
  plot.data.push_back(fmt::format("0 {:.17g} {:.17g} {:.17g}\n", e.limit, low, high));
  plot.data.push_back(fmt::format("0 {:.17g}\n{:.17g} {:.17g}\n", e.limit, 1.1 * x_max, e.limit + e.amplitude * 1.1 * x_max));
  const std::string title = fmt::format("{} at mu_s = {:g} ({}): y_inf = {} [{}, {}] (95%), g = {:.3g}{}", row.quantity,
                                        t.request.mu_s, t.request.estimate, number(e.limit), number(e.interval95.low),
                                        number(e.interval95.high), e.exponent, e.exponent_fixed ? " (fixed)" : "");
  plot.script = "set grid\nset key top left box opaque\n";
  plot.script += "set title " + gnuplot_quote(title) + "\n";
  plot.script += fmt::format("set xlabel {}\nset ylabel {}\n", gnuplot_quote(fmt::format("N^-{:.3g}", e.exponent)),
                             gnuplot_quote(row.quantity));
  plot.script += fmt::format("set xrange [{:.17g}:{:.17g}]\nset offsets 0, 0, graph 0.1, graph 0.1\n", -0.05 * x_max,
                             1.15 * x_max);
  plot.script +=
      "plot 'd2.dat' using 1:2 with lines lw 2 lc rgb '#2471a3' title 'fit y_inf + a N^-g', "
      "'d0.dat' using 1:2:3:4 with yerrorbars pt 7 ps 1.2 lc rgb '#c0392b' title 'measured (95%)', "
      "'d1.dat' using 1:2:3:4 with yerrorbars pt 5 ps 1.4 lc rgb '#1e8449' title 'N -> inf (95%)'\n";
  return plot;
}

}  // namespace flowarrest::reports
