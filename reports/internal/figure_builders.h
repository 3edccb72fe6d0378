#pragma once
// The figure builders behind reports/figures.h, one per figure; each returns its plot or why
// it cannot be drawn.
#include "reports/internal/figure_support.h"

namespace flowarrest::reports::internal {

Figure phase_diagram(const FigureInput& in);     // Fig. 2a
Figure phase_collapse(const FigureInput& in);    // Fig. 2b
Figure flow_rheology(const FigureInput& in);     // Fig. 3
Figure contact_structure(const FigureInput& in); // Fig. 4
Figure critical_values(const FigureInput& in);   // Fig. 5
Figure timeseries(const FigureInput& in);        // Fig. 1b
Figure arrest_time(const FigureInput& in);       // mean arrest time with the divergence fit

}  // namespace flowarrest::reports::internal
