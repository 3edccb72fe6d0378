#pragma once
// A log-log panel of one scaling law of the flowing states (flow_scaling.h): each boundary's
// points with y error bars and, where fitted, its power law drawn across the points' range.
#include <string>
#include <vector>

#include "reports/internal/figure_support.h"

namespace flowarrest::reports::internal {

struct ScalingPanel {
  std::vector<std::string> terms;
  int points = 0;                  // positive points drawn
  std::vector<std::string> unfitted;  // "mu_s = 0.3: <reason>" per boundary not fitted
};

// symbol names the exponent in the legend ("alpha"). Without draw_points only the fitted laws
// are drawn (the figure shows the points itself).
ScalingPanel scaling_panel(Plot& plot, const FigureInput& in, const std::vector<Boundary>& boundaries,
                           ScalingSeries FlowScaling::*series, const std::string& symbol, bool draw_points = true);

}  // namespace flowarrest::reports::internal
