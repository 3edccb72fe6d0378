#pragma once
// Scaling laws of the flowing steady states of each flow-arrest boundary (mu_s, p_a, N), the
// paper's Fig. 3 and 4b:
//   alpha   mu - mu_c ~ I^alpha
//   beta    phi_c - phi ~ I^beta
//   xi      a^c/Z ~ mu^xi
// over the boundary's state points whose outcome is flow (mixed points are left out: some of
// their runs arrested). mu_c and phi_c are the boundary's bracketed critical values; without
// them alpha or beta is not fitted. Another campaign may supply mu_c and phi_c (FitCritical):
// one of longer runs brackets a transition that a campaign of flowing states, run shorter,
// does not, and a steady flowing state does not depend on the run length. Points where the fitted quantity is not positive (a flowing
// point below the bracket midpoint) cannot enter a log-log fit and are left out.
#include <cstdint>
#include <string>
#include <vector>

#include "db/store.h"
#include "reports/critical_table.h"
#include "analysis/line_fit.h"

namespace flowarrest::reports {

// One scaling law's data and fit: (x, y) with y's standard error, for every flowing point
// with the observables measured (y may be <= 0; the fit ignores those points).
struct ScalingSeries {
  std::vector<double> x, y, y_error;
  analysis::PowerLawFit fit;
};

struct FlowScaling {
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  int flowing_points = 0;
  ScalingSeries alpha, beta, xi;
  std::string critical_from;  // the campaign whose mu_c and phi_c alpha and beta used; empty: its own
};

// Where alpha and beta take mu_c and phi_c from: the named campaign's table wherever it has a
// row of the same (mu_s, p_a, N), else the campaign's own.
struct FitCritical {
  const CriticalTable* table = nullptr;
  std::string campaign;
};

// The named laws, in column order, with their plain and LaTeX descriptions.
struct ScalingLaw {
  const char* name;    // alpha | beta | xi
  const char* law;     // "mu - mu_c ~ I^alpha"
  ScalingSeries FlowScaling::*series;
};
extern const std::vector<ScalingLaw> kScalingLaws;

// The state points with at least one done run: those the tables and figures measure.
std::vector<db::StatePoint> measured_points(const std::vector<db::StatePoint>& points);

// One entry per boundary of the critical table (sorted the same way), from the campaign's
// state points.
std::vector<FlowScaling> flow_scalings(const std::vector<db::StatePoint>& points, const CriticalTable& critical,
                                       const FitCritical& fit_critical = {});

// "0.45 ± 0.03 (5 points)", or "not fitted: <reason>".
std::string display(const analysis::PowerLawFit& fit);

// Markdown: mu_s, p_a, N, flowing points, one column per law, then where mu_c and phi_c came
// from. CSV: mu_s,p_a,N, flowing_points, per law L: L,L_err,L_amplitude,L_points,L_why_not,
// then critical_from (empty: the campaign's own).
std::string render_flow_scaling_markdown(const std::vector<FlowScaling>& scalings);
std::string render_flow_scaling_csv(const std::vector<FlowScaling>& scalings);

}  // namespace flowarrest::reports
