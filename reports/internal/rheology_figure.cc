// Fig. 3: mu - mu_c (a) and phi_c - phi (b) against I for the flowing states, log-log, with
// the fitted power laws (flow_scaling.h).
#include <fmt/format.h>

#include "reports/internal/figure_builders.h"
#include "reports/internal/scaling_panel.h"

namespace flowarrest::reports::internal {

Figure flow_rheology(const FigureInput& in) {
  const auto boundaries = boundaries_of(in.points);
  Plot plot;
  plot.width = 1200;
  plot.height = 560;
  const ScalingPanel mu = scaling_panel(plot, in, boundaries, &FlowScaling::alpha, "alpha");
  const ScalingPanel phi = scaling_panel(plot, in, boundaries, &FlowScaling::beta, "beta");
  if (mu.points == 0 && phi.points == 0) {
    return {.plot = std::nullopt,
            .why_not = "no flowing state point above a bracketed mu_c or below a bracketed phi_c",
            .notes = {}};
  }
  Figure figure;
  for (const auto& u : mu.unfitted) figure.notes.push_back("flow_rheology (mu - mu_c): " + u);
  for (const auto& u : phi.unfitted) figure.notes.push_back("flow_rheology (phi_c - phi): " + u);
  auto panel = [](const ScalingPanel& p, const char* ylabel) {
    std::string s = fmt::format("set ylabel '{}'\n", ylabel);
    if (p.terms.empty()) return s + empty_panel("no points") + "set logscale xy\nset format x '%.0e'\nset format y '%.0e'\n";
    return s + plot_command(p.terms);
  };
  plot.script = "set multiplot layout 1,2 title " +
                gnuplot_quote("Flowing states against the inertial number, campaign " + in.campaign) + "\n" +
                "set grid\nset key top left box opaque\nset logscale xy\nset format x '%.0e'\nset format y '%.0e'\n"
                "set xlabel 'I'\nset offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n" +
                panel(mu, "mu - mu_c") + panel(phi, "phi_c - phi") + "unset multiplot\n";
  figure.plot = std::move(plot);
  return figure;
}

}  // namespace flowarrest::reports::internal
