#include "reports/path_fabric.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "reports/critical_table.h"
#include "reports/internal/figure_support.h"
#include "reports/table_text.h"

namespace flowarrest::reports {

namespace {

using Key = std::tuple<double, double, std::int64_t>;  // (mu_s, p_a, N)

Key key_of(const PathState& s) { return {s.mu_s, s.pressure, s.n}; }

struct Arrested {
  std::vector<double> mu, a_over_z;
};

Arrested arrested_of(const std::vector<PathState>& states, const std::string& path, const Key& key) {
  Arrested a;
  for (const auto& s : states) {
    if (s.path != path || key_of(s) != key || !s.arrested || !(s.z > 0)) continue;
    a.mu.push_back(s.mu);
    a.a_over_z.push_back(s.a_over_z());
  }
  return a;
}

std::optional<analysis::LineFit> line_through(const Arrested& a, std::string& why_not) {
  const bool distinct = std::any_of(a.mu.begin(), a.mu.end(), [&](double m) { return m != a.mu.front(); });
  if (a.mu.size() < 3 || !distinct) {
    why_not = fmt::format("{} arrested state(s): a line needs three at distinct mu", a.mu.size());
    return std::nullopt;
  }
  return analysis::fit_line(a.mu, a.a_over_z);
}

std::string verdict(const PathFabricRow& r) {
  if (!r.offset) return r.why_not.empty() ? "reference" : r.why_not;
  const auto& o = *r.offset;
  if (o.low95 <= 0 && 0 <= o.high95) return "on the reference line";
  return fmt::format("off the line by {:.2g} ({:.1f} standard errors)", o.offset, std::abs(o.offset) / o.error);
}

}  // namespace

std::vector<PathState> read_path_states(const db::Store& store, const std::vector<PathCampaign>& paths) {
  std::vector<PathState> states;
  for (const auto& path : paths) {
    const auto table = store.query(
        "SELECT r.mu_s, r.pressure, r.n, r.stress_ratio, res.outcome, res.mu, res.Z, res.ac FROM runs r"
        " JOIN results res ON res.run_id = r.id JOIN campaign_runs cr ON cr.run_id = r.id"
        " WHERE cr.campaign_id = ? AND r.status = 'done' AND res.outcome IN ('arrest', 'flow')"
        " AND res.mu IS NOT NULL AND res.Z IS NOT NULL AND res.ac IS NOT NULL ORDER BY r.id",
        {std::to_string(path.campaign_id)});
    for (const auto& row : table.rows) {
      PathState s;
      s.path = path.label;
      s.mu_s = std::stod(row[0]), s.pressure = std::stod(row[1]), s.n = std::stoll(row[2]);
      s.stress_ratio = std::stod(row[3]);
      s.arrested = row[4] == "arrest";
      s.mu = std::stod(row[5]), s.z = std::stod(row[6]), s.ac = std::stod(row[7]);
      states.push_back(s);
    }
  }
  return states;
}

PathFabricTable build_path_fabric_table(const std::vector<PathState>& states, const std::vector<std::string>& paths) {
  if (paths.empty()) throw std::invalid_argument("no path given");
  PathFabricTable table;
  table.reference = paths.front();
  std::vector<Key> keys;
  for (const auto& s : states) {
    if (s.path == table.reference && std::find(keys.begin(), keys.end(), key_of(s)) == keys.end()) keys.push_back(key_of(s));
  }
  if (keys.empty()) throw std::invalid_argument("the reference path '" + table.reference + "' has no flowing or arrested run");
  std::sort(keys.begin(), keys.end());
  // With other paths, only where one of them has states: the reference's other boundaries
  // compare with nothing.
  if (paths.size() > 1) {
    std::erase_if(keys, [&](const Key& key) {
      return std::none_of(states.begin(), states.end(), [&](const PathState& s) { return s.path != table.reference && key_of(s) == key; });
    });
  }
  for (const Key& key : keys) {
    std::optional<analysis::LineFit> reference_line;
    for (const std::string& path : paths) {
      PathFabricRow row;
      row.path = path;
      std::tie(row.mu_s, row.pressure, row.n) = key;
      for (const auto& s : states) {
        if (s.path == path && key_of(s) == key) (s.arrested ? row.arrested : row.flowing) += 1;
      }
      if (row.arrested + row.flowing == 0) continue;
      const Arrested a = arrested_of(states, path, key);
      row.line = line_through(a, row.why_not);
      if (path == table.reference) {
        reference_line = row.line;
      } else if (!reference_line) {
        row.why_not = "the reference has no line here";
      } else {
        const auto offset = analysis::offset_from_line(*reference_line, a.mu, a.a_over_z);
        row.offset = offset.offset;
        if (!offset.offset) row.why_not = offset.why_not;
      }
      table.rows.push_back(row);
    }
  }
  return table;
}

std::string render_path_fabric_markdown(const PathFabricTable& t) {
  std::string out = fmt::format(
      "a^c/Z against mu for the arrested states of each path: the line a + b mu through them (least squares, "
      "standard errors), and their mean offset from the line of `{}` at the same (mu_s, p_a, N), with its standard "
      "error (their scatter and the reference line's error at their mean mu) and 95% interval (Student t, "
      "Welch-Satterthwaite degrees of freedom).\n\n"
      "| path | mu_s | p_a | N | arrested | flowing | a | b | offset | 95% | verdict |\n"
      "|---|---:|---:|---:|---:|---:|---|---|---|---|---|\n",
      t.reference);
  for (const auto& r : t.rows) {
    std::string a = "", b = "";
    if (r.line) {
      a = with_error(r.line->intercept, r.line->intercept_error());
      b = with_error(r.line->slope, r.line->slope_error());
    }
    const std::string offset = r.offset ? with_error(r.offset->offset, r.offset->error) : "";
    const std::string interval = r.offset ? fmt::format("[{:.3g}, {:.3g}]", r.offset->low95, r.offset->high95) : "";
    out += fmt::format("| {} | {:g} | {:g} | {} | {} | {} | {} | {} | {} | {} | {} |\n", markdown_escape(r.path), r.mu_s,
                       r.pressure, r.n, r.arrested, r.flowing, a, b, offset, interval, markdown_escape(verdict(r)));
  }
  return out;
}

std::string render_path_fabric_csv(const PathFabricTable& t) {
  std::string out = "path,mu_s,p_a,N,arrested,flowing,intercept,slope,slope_error,offset,offset_error,low95,high95\n";
  for (const auto& r : t.rows) {
    out += fmt::format("{},{},{},{},{},{},", csv_field(r.path), full_precision(r.mu_s), full_precision(r.pressure), r.n,
                       r.arrested, r.flowing);
    out += r.line ? fmt::format("{},{},{},", full_precision(r.line->intercept), full_precision(r.line->slope),
                                full_precision(r.line->slope_error()))
                  : std::string(",,,");
    out += r.offset ? fmt::format("{},{},{},{}", full_precision(r.offset->offset), full_precision(r.offset->error),
                                  full_precision(r.offset->low95), full_precision(r.offset->high95))
                    : std::string(",,,");
    out += "\n";
  }
  return out;
}

Plot path_fabric_plot(const std::vector<PathState>& states, const PathFabricTable& table) {
  static const char* kColours[] = {"#000000", "#c0392b", "#2471a3", "#27ae60", "#8e44ad", "#d68910"};
  std::vector<std::string> paths;
  std::vector<double> frictions;
  for (const auto& r : table.rows) {
    if (std::find(paths.begin(), paths.end(), r.path) == paths.end()) paths.push_back(r.path);
    if (std::find(frictions.begin(), frictions.end(), r.mu_s) == frictions.end()) frictions.push_back(r.mu_s);
  }
  Plot plot;
  std::vector<std::string> terms;
  auto data = [&](std::string text) { return internal::add_data(plot, std::move(text)); };
  for (std::size_t p = 0; p < paths.size(); ++p) {
    const char* colour = kColours[p % std::size(kColours)];
    for (std::size_t f = 0; f < frictions.size(); ++f) {
      for (const bool arrested : {true, false}) {
        std::string rows;
        for (const auto& s : states) {
          if (s.path == paths[p] && s.mu_s == frictions[f] && s.arrested == arrested && s.a_over_z() > 0) {
            rows += fmt::format("{:.17g} {:.17g}\n", s.mu, s.a_over_z());
          }
        }
        if (rows.empty()) continue;
        static const int kShapes[] = {7, 9, 13, 5, 11};  // filled circle, triangle, diamond, square, inverted triangle
        const int shape = kShapes[f % std::size(kShapes)] - (arrested ? 0 : 1);  // open: the one before
        terms.push_back(fmt::format("{} using 1:2 with points pt {} ps 1.3 lc rgb '{}' title {}", data(rows), shape, colour,
                                    gnuplot_quote(fmt::format("{}, mu_s = {:g}, {}", paths[p], frictions[f],
                                                              arrested ? "arrested" : "flowing"))));
      }
    }
  }
  for (const auto& r : table.rows) {
    if (r.path != table.reference || !r.line) continue;
    double lo = 1e300, hi = -1e300;
    for (const auto& s : states) {
      if (s.arrested && s.mu_s == r.mu_s) lo = std::min(lo, s.mu), hi = std::max(hi, s.mu);
    }
    std::string line;  // sampled: a straight line is curved on the log axis
    for (int k = 0; k <= 20; ++k) {
      const double mu = lo + (hi - lo) * k / 20.0, y = r.line->intercept + r.line->slope * mu;
      if (y > 0) line += fmt::format("{:.17g} {:.17g}\n", mu, y);
    }
    if (line.empty()) continue;
    terms.push_back(fmt::format("{} using 1:2 with lines lw 2 dt 2 lc rgb '#555555' title {}", data(line),
                                gnuplot_quote(fmt::format("{} line, mu_s = {:g}", table.reference, r.mu_s))));
  }
  plot.script = "set title " + gnuplot_quote("a^c/Z against mu along each protocol path") + "\n";
  // Flowing states reach a^c/Z ~ 1 where arrested ones stay below 0.1: a log scale shows both.
  plot.script += "set grid\nset key outside right\nset xlabel 'mu'\nset ylabel 'a^c / Z'\nset logscale y\n";
  plot.script += terms.empty() ? internal::empty_panel("no flowing or arrested run") : internal::plot_command(terms);
  plot.width = 1100;
  return plot;
}

}  // namespace flowarrest::reports
