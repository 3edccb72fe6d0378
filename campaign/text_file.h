#pragma once
// Whole small text files (specs, records, settings, tables): read in one go, written atomically.
#include <filesystem>
#include <optional>
#include <string>

namespace flowarrest {

// Writes through a temporary file next to the target and renames it, so that a reader never
// sees a partial file. Throws std::invalid_argument naming the path when it cannot.
void write_atomically(const std::string& path, const std::string& text);

// The file's contents; nothing when it cannot be opened.
std::optional<std::string> read_text(const std::filesystem::path& path);

}  // namespace flowarrest
