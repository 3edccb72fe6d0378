#pragma once
// Reading one named observable of a state point (db::kMeasuredNames order).
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"

namespace flowarrest::reports::internal {

// The observable's mean and standard error, when measured (finite).
std::optional<db::Measured> measured(const std::vector<db::Measured>& values, const std::string& name);

}  // namespace flowarrest::reports::internal
