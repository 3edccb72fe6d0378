#pragma once
// Aggregating the runs (seeds) of one state point: its outcome and the combined means.
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"

namespace flowarrest::db::internal {

// One run of a state point, as far as aggregation cares.
struct PointRun {
  bool done = false;
  std::string outcome;                  // of a done run
  std::optional<double> t_arrest_tc;
  std::vector<Measured> measured;       // kMeasuredNames order; NaN mean where not measured
};

// The mean of k run means, with error sqrt(s^2/k + mean(err^2)/k): s, the sample standard
// deviation of the means, is the seed-to-seed scatter (0 for k = 1), and mean(err^2)/k the
// runs' own errors propagated to the mean. Runs with a NaN mean are left out; NaN when none
// is left.
Measured combine_run_means(const std::vector<Measured>& runs);

StatePoint aggregate_state_point(const RunCoordinates& at, const std::vector<PointRun>& runs);

}  // namespace flowarrest::db::internal
