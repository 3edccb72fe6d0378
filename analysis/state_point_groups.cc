#include "analysis/state_point_groups.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

namespace flowarrest::analysis {

std::vector<std::vector<db::StatePoint>> group_by_boundary(const std::vector<db::StatePoint>& points) {
  std::map<std::tuple<double, double, std::int64_t>, std::vector<db::StatePoint>> by_boundary;
  for (const auto& point : points) {
    by_boundary[{point.at.mu_s, point.at.pressure, point.at.n}].push_back(point);
  }
  std::vector<std::vector<db::StatePoint>> groups;
  groups.reserve(by_boundary.size());
  for (auto& [boundary, group] : by_boundary) {
    std::stable_sort(group.begin(), group.end(), [](const db::StatePoint& a, const db::StatePoint& b) {
      return a.at.stress_ratio < b.at.stress_ratio;
    });
    groups.push_back(std::move(group));
  }
  return groups;
}

std::size_t measured_index(std::string_view name) {
  const auto& names = db::kMeasuredNames;
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) throw std::invalid_argument("unknown observable '" + std::string(name) + "'");
  return static_cast<std::size_t>(found - names.begin());
}

const db::Measured& measured(const db::StatePoint& point, std::string_view name) {
  const std::size_t index = measured_index(name);
  if (index >= point.measured.size()) {
    throw std::invalid_argument("state point at stress ratio " + std::to_string(point.at.stress_ratio) +
                                " has no measurement of " + std::string(name));
  }
  return point.measured[index];
}

}  // namespace flowarrest::analysis
