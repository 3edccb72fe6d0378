#include "reports/internal/scaling_panel.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace flowarrest::reports::internal {

namespace {

const Boundary* boundary_of(const std::vector<Boundary>& boundaries, const FlowScaling& s) {
  for (const auto& b : boundaries) {
    if (b.mu_s == s.mu_s && b.pressure == s.pressure && b.n == s.n) return &b;
  }
  return nullptr;
}

}  // namespace

ScalingPanel scaling_panel(Plot& plot, const FigureInput& in, const std::vector<Boundary>& boundaries,
                           ScalingSeries FlowScaling::*member, const std::string& symbol, bool draw_points) {
  ScalingPanel panel;
  for (const auto& scaling : in.scalings) {
    const Boundary* b = boundary_of(boundaries, scaling);
    if (!b) continue;
    const ScalingSeries& s = scaling.*member;
    std::string data;
    double x_low = 0, x_high = 0;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!(s.x[i] > 0 && s.y[i] > 0)) continue;
      x_low = data.empty() ? s.x[i] : std::min(x_low, s.x[i]);
      x_high = data.empty() ? s.x[i] : std::max(x_high, s.x[i]);
      data += fmt::format("{} {} {}\n", number(s.x[i]), number(s.y[i]), number(s.y_error[i]));
      ++panel.points;
    }
    if (data.empty()) {
      if (!s.fit.fit && scaling.flowing_points > 0) panel.unfitted.push_back(b->label + ": " + s.fit.why_not);
      continue;
    }
    if (draw_points) {
      panel.terms.push_back(fmt::format("{} using 1:2:3 with yerrorbars pt 7 ps 1.3 lc {} notitle",
                                        add_data(plot, std::move(data)), b->colour));
    }
    if (!s.fit.fit) {
      panel.unfitted.push_back(b->label + ": " + s.fit.why_not);
      continue;
    }
    const auto& f = *s.fit.fit;
    const std::string value = f.exponent_error > 0 ? with_error(f.exponent, f.exponent_error) : fmt::format("{:.3g}", f.exponent);
    // The fitted law over the points' range, sampled in a data block so the log axis stays exact.
    std::string line;
    for (int k = 0; k <= 40; ++k) {
      const double x = x_low * std::pow(x_high / x_low, k / 40.0);
      line += fmt::format("{} {}\n", number(x), number(f.amplitude * std::pow(x, f.exponent)));
    }
    panel.terms.push_back(fmt::format("{} using 1:2 with lines lw 2 lc {} title {}", add_data(plot, std::move(line)),
                                      b->colour, gnuplot_quote(fmt::format("{}: {} = {}", b->label, symbol, value))));
  }
  return panel;
}

}  // namespace flowarrest::reports::internal
