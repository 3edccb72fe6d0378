#include "reports/internal/measured.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flowarrest::reports::internal {

std::optional<db::Measured> measured(const std::vector<db::Measured>& values, const std::string& name) {
  const auto it = std::find(db::kMeasuredNames.begin(), db::kMeasuredNames.end(), name);
  if (it == db::kMeasuredNames.end()) throw std::logic_error("unknown measured name " + name);
  const auto k = static_cast<std::size_t>(it - db::kMeasuredNames.begin());
  if (k >= values.size() || !std::isfinite(values[k].mean)) return std::nullopt;
  return values[k];
}

}  // namespace flowarrest::reports::internal
