#pragma once
// The schema's history: migration k brings a database from version k - 1 to version k.
// A released migration is never edited; a schema change is a new step at the end.
#include <string_view>
#include <vector>

namespace flowarrest::db::internal {

struct Migration {
  int version;
  std::string_view description;
  std::string_view sql;  // may hold several statements
};

// In order of version, starting at 1 with no gaps.
const std::vector<Migration>& migrations();

}  // namespace flowarrest::db::internal
