#pragma once
// How far a set of points lies from a line fitted to other points: whether states reached
// along one protocol path follow the relation that states of another path define (a^c/Z
// against mu for arrested states; docs/protocol-paths.md).
//
// The offset is the mean residual y - (a + b x) of the points. Its variance adds the points'
// own scatter, s_r^2 / n, to the reference line's uncertainty at their mean x,
// sigma^2 (1/n_ref + (x_mean - x_mean_ref)^2 / Sxx_ref); the 95% interval is Student's t with
// the Welch-Satterthwaite degrees of freedom of the two (n - 1 and n_ref - 2).
#include <optional>
#include <string>
#include <vector>

#include "analysis/line_fit.h"

namespace flowarrest::analysis {

struct LineOffset {
  double offset = 0, error = 0;  // mean residual and its standard error
  double low95 = 0, high95 = 0;
  double degrees_of_freedom = 0;
  int points = 0;
};

struct LineOffsetResult {
  std::optional<LineOffset> offset;
  std::string why_not;  // set when offset is empty
};

// Refused, with the reason, for fewer than two points, a reference of fewer than three, or
// xs and ys of different sizes.
LineOffsetResult offset_from_line(const LineFit& reference, const std::vector<double>& xs, const std::vector<double>& ys);

}  // namespace flowarrest::analysis
