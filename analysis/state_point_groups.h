#pragma once
// State points grouped by flow-arrest boundary: one boundary per (mu_s, pressure, n), along
// which only the applied stress ratio varies. Critical-value estimation and adaptive
// refinement both work one boundary at a time.
#include <cstddef>
#include <string_view>
#include <vector>

#include "db/store.h"

namespace flowarrest::analysis {

// Groups ordered by (mu_s, pressure, n); points in a group ordered by applied stress ratio.
// Coordinates are compared exactly: they come from the same campaign config values.
std::vector<std::vector<db::StatePoint>> group_by_boundary(const std::vector<db::StatePoint>& points);

// Position of an observable in db::kMeasuredNames; throws std::invalid_argument for an
// unknown name.
std::size_t measured_index(std::string_view name);

// The point's measurement of that observable; throws std::invalid_argument when the point
// carries no measurements (a pending point that has no done run).
const db::Measured& measured(const db::StatePoint& point, std::string_view name);

}  // namespace flowarrest::analysis
