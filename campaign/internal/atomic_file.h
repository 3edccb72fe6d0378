#pragma once
#include <string>

namespace flowarrest::internal {

// Writes through a temporary file next to the target and renames it, so that a reader never
// sees a partial file. Throws std::invalid_argument naming the path when it cannot.
void write_atomically(const std::string& path, const std::string& text);

}  // namespace flowarrest::internal
