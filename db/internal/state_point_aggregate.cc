#include "db/internal/state_point_aggregate.h"

#include <cmath>
#include <limits>

namespace flowarrest::db::internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A point whose runs all failed has no physical outcome at all, which is not the paper's
// "mixed" (some seeds arrested, some flowed). One failed seed among others still keeps a point
// from being arrest or flow: every seed must agree (docs/critical-values.md, section 1).
std::string point_outcome(const StatePoint& p) {
  if (p.done < p.runs) return "pending";
  if (p.failed == p.runs) return "failed";
  if (p.arrested == p.runs) return "arrest";
  if (p.flowing == p.runs) return "flow";
  return "mixed";
}

// A failed run's numbers describe no steady state (a packing blown apart reads phi ~ 1e-6).
bool measures_a_state(const PointRun& run) { return run.done && run.outcome != "failed"; }

void count_outcome(StatePoint& p, const std::string& outcome) {
  if (outcome == "arrest") ++p.arrested;
  else if (outcome == "flow") ++p.flowing;
  else if (outcome == "undecided") ++p.undecided;
  else ++p.failed;
}

std::optional<double> mean_arrest_time(const std::vector<PointRun>& runs) {
  double sum = 0;
  int count = 0;
  for (const PointRun& run : runs) {
    if (!run.done || run.outcome != "arrest" || !run.t_arrest_tc) continue;
    sum += *run.t_arrest_tc;
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

std::vector<Measured> combine_measured(const std::vector<PointRun>& runs) {
  std::vector<Measured> combined;
  combined.reserve(kMeasuredNames.size());
  std::vector<Measured> per_run;  // one buffer for every name: 10^4 points and more are aggregated at once
  per_run.reserve(runs.size());
  for (std::size_t i = 0; i < kMeasuredNames.size(); ++i) {
    per_run.clear();
    for (const PointRun& run : runs) {
      if (measures_a_state(run) && i < run.measured.size()) per_run.push_back(run.measured[i]);
    }
    combined.push_back(combine_run_means(per_run));
  }
  return combined;
}

}  // namespace

Measured combine_run_means(const std::vector<Measured>& runs) {
  double sum = 0, sum_err2 = 0;
  int k = 0;
  for (const Measured& m : runs) {
    if (std::isnan(m.mean)) continue;
    sum += m.mean;
    sum_err2 += m.error * m.error;
    ++k;
  }
  if (k == 0) return {kNaN, kNaN};
  const double mean = sum / k;
  double squared_deviations = 0;
  for (const Measured& m : runs) {
    if (!std::isnan(m.mean)) squared_deviations += (m.mean - mean) * (m.mean - mean);
  }
  const double scatter2 = k > 1 ? squared_deviations / (k - 1) : 0.0;
  return {mean, std::sqrt(scatter2 / k + (sum_err2 / k) / k)};
}

StatePoint aggregate_state_point(const RunCoordinates& at, const std::vector<PointRun>& runs) {
  StatePoint p;
  p.at = at;
  p.at.seed = 0;
  p.runs = static_cast<int>(runs.size());
  for (const PointRun& run : runs) {
    if (!run.done) continue;
    ++p.done;
    count_outcome(p, run.outcome);
  }
  p.outcome = point_outcome(p);
  p.measured = combine_measured(runs);
  p.mean_t_arrest_tc = mean_arrest_time(runs);
  return p;
}

}  // namespace flowarrest::db::internal
