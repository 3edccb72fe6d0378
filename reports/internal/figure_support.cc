#include "reports/internal/figure_support.h"

#include <algorithm>
#include <fmt/format.h>
#include <set>
#include <tuple>

namespace flowarrest::reports::internal {

std::vector<Boundary> boundaries_of(const std::vector<db::StatePoint>& points) {
  std::set<std::tuple<double, double, std::int64_t>> keys;
  std::set<std::pair<double, std::int64_t>> pressure_and_n;
  for (const auto& sp : points) {
    keys.insert({sp.at.mu_s, sp.at.pressure, sp.at.n});
    pressure_and_n.insert({sp.at.pressure, sp.at.n});
  }
  std::vector<Boundary> out;
  for (const auto& [mu_s, pressure, n] : keys) {
    Boundary b{.mu_s = mu_s, .pressure = pressure, .n = n, .colour = static_cast<int>(out.size()) + 1,
               .label = "mu_s = " + short_number(mu_s)};
    if (pressure_and_n.size() > 1) b.label += fmt::format(", p_a = {:g}, N = {}", pressure, n);
    out.push_back(std::move(b));
  }
  return out;
}

std::string outcome_of(const db::StatePoint& sp) {
  if (sp.outcome == "arrest" || sp.outcome == "flow" || sp.outcome == "mixed") return sp.outcome;
  if (sp.arrested > 0 && sp.flowing > 0) return "mixed";
  if (sp.arrested > 0) return "arrest";
  if (sp.flowing > 0) return "flow";
  return "";
}

int point_type(const std::string& outcome) {
  if (outcome == "arrest") return 6;
  if (outcome == "flow") return 7;
  return 3;
}

std::string number(double v) { return fmt::format("{:.17g}", v); }
std::string short_number(double v) { return fmt::format("{:g}", v); }

std::optional<double> critical_value(const FigureInput& in, const db::RunCoordinates& at, const std::string& name) {
  const CriticalRow* row = find_row(in.critical, at.mu_s, at.pressure, at.n);
  if (!row) return std::nullopt;
  return cell(*row, name).value;
}

std::optional<double> record_value(const FigureInput& in, const Boundary& b, const std::string& name) {
  for (const auto& r : in.records) {
    if (r.mu_s == b.mu_s && r.pressure == b.pressure && r.n == b.n && r.name == name) return r.value;
  }
  return std::nullopt;
}

std::string frame(const std::string& title) {
  return "set grid\nset key outside right top box opaque\nset title " + gnuplot_quote(title) + "\n";
}

std::vector<std::string> colour_keys(const std::vector<Boundary>& boundaries) {
  std::vector<std::string> keys;
  for (const auto& b : boundaries) {
    keys.push_back(fmt::format("NaN with lines lw 3 lc {} title {}", b.colour, gnuplot_quote(b.label)));
  }
  return keys;
}

std::vector<std::string> outcome_keys() {
  std::vector<std::string> keys;
  for (const char* outcome : {"arrest", "flow", "mixed"}) {
    keys.push_back(fmt::format("NaN with points pt {} ps 1.6 lc rgb 'black' title '{}'", point_type(outcome), outcome));
  }
  return keys;
}

std::string plot_command(const std::vector<std::string>& terms) {
  std::string s = "plot ";
  for (std::size_t k = 0; k < terms.size(); ++k) s += (k ? ", \\\n  " : "") + terms[k];
  return s + "\n";
}

std::string empty_panel(const std::string& message) {
  return "unset logscale\nset xrange [0:1]\nset yrange [0:1]\nset format x ''\nset format y ''\nset label 1 " +
         gnuplot_quote(message) + " at graph 0.5, graph 0.5 center\nplot NaN notitle\nunset label 1\nset autoscale\n"
         "set format x '% h'\nset format y '% h'\n";
}

std::string add_data(Plot& plot, std::string data) {
  const std::string name = fmt::format("'d{}.dat'", plot.data.size());
  plot.data.push_back(std::move(data));
  return name;
}

Scatter outcome_scatter(Plot& plot, const std::vector<Boundary>& boundaries, const std::vector<db::StatePoint>& points,
                        const PlacePoint& place, bool error_bars) {
  Scatter scatter;
  for (const auto& b : boundaries) {
    for (const char* outcome : {"arrest", "flow", "mixed"}) {
      std::string data;
      for (const auto& sp : points) {
        if (!b.holds(sp.at) || outcome_of(sp) != outcome) continue;
        const std::optional<PointXY> p = place(sp);
        if (!p) continue;
        data += fmt::format("{} {} {} {}\n", number(p->x), number(p->y), number(p->x_error), number(p->y_error));
        ++scatter.points;
      }
      if (data.empty()) continue;
      scatter.any_arrest = scatter.any_arrest || std::string(outcome) != "flow";
      scatter.any_flow = scatter.any_flow || std::string(outcome) != "arrest";
      const std::string file = add_data(plot, std::move(data));
      scatter.terms.push_back(
          error_bars ? fmt::format("{} using 1:2:3:4 with xyerrorbars pt {} ps 1.4 lw 1.2 lc {} notitle", file,
                                   point_type(outcome), b.colour)
                     : fmt::format("{} using 1:2 with points pt {} ps 1.4 lw 1.2 lc {} notitle", file,
                                   point_type(outcome), b.colour));
    }
  }
  return scatter;
}

}  // namespace flowarrest::reports::internal
