#pragma once
// Reading a finished run's directory (summary.json, timeseries.csv) into database records.
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "db/store.h"

namespace flowarrest {

class RunResultError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws RunResultError naming the file when the summary is missing or malformed.
db::ResultRecord read_run_result(const std::filesystem::path& run_dir);
// At most max_points rows, with time in collision times: half of them evenly spaced, half
// geometrically from the start (every early sample kept), and the signed shear strain
// integrated over every sample.
std::vector<db::TimeseriesPoint> read_downsampled_timeseries(const std::filesystem::path& run_dir,
                                                             double collision_time,
                                                             std::size_t max_points = 200);
double read_collision_time(const std::filesystem::path& run_dir);

}  // namespace flowarrest
