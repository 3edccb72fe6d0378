#pragma once
// From a boundary's critical stress ratio x_c to the values the paper reports there. mu_c is
// the internal stress ratio at x_c: a line of the runs' steady mu against x, fitted over the
// state points nearest x_c, read at x_c and at the interval's ends. phi_c, Z_c and a_c^c are
// extracted at the boundary between arrested and flowing states (Srivastava et al., Soft Matter
// 2022, section 3.3), as the midpoint of its two sides; here the sides are the arrested runs at the
// stress ratio nearest x_c that has any, and the flowing runs likewise. Their intervals are
// Welch's for the midpoint of two means: at three runs a side a bootstrap over the runs
// undercovers (see analysis/critical_point_test.cc). See docs/critical-values.md.
#include <optional>
#include <span>

#include "analysis/interval.h"

namespace flowarrest::analysis {

// One done run's steady-state observables (mean over its window; NaN when not measured).
struct RunObservables {
  double x = 0;  // tau_a/p_a
  bool arrested = false;
  double mu = kNaN, phi = kNaN, Z = kNaN, ac = kNaN;
};

struct MappedValue {
  double value = kNaN;
  Interval interval68, interval95;
};

// The internal stress ratio at x_c, with x_c's intervals carried through the line and the
// line's own standard error at each end added in quadrature. Nothing with fewer than two
// distinct stress ratios among the runs with a measured mu.
std::optional<MappedValue> internal_stress_ratio_at(std::span<const RunObservables> runs, double x_c,
                                                    const Interval& x_c68, const Interval& x_c95);

enum class Observable { kPhi, kZ, kAc };

// The midpoint of the arrested and the flowing side at x_c, with Welch's intervals (unbounded
// with a single run on each side). Nothing when a side has no run with the observable measured.
std::optional<MappedValue> boundary_value_at(std::span<const RunObservables> runs, double x_c, Observable which);

}  // namespace flowarrest::analysis
