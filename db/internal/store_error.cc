#include "db/internal/store_error.h"

#include <algorithm>

namespace flowarrest::db::internal {

StoreError store_error(const std::string& path, const std::string& message) {
  std::string line = path + ": " + message;
  std::replace_if(line.begin(), line.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return StoreError(line);
}

}  // namespace flowarrest::db::internal
