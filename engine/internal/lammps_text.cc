#include "engine/internal/lammps_text.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>

#include "engine/lammps_data.h"  // DataFileError

namespace flowarrest::engine::internal {

std::string_view trim(std::string_view text) {
  const std::size_t first = text.find_first_not_of(kBlank);
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(kBlank) - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view text) {
  std::vector<std::string_view> fields;
  std::size_t start = text.find_first_not_of(kBlank);
  while (start != std::string_view::npos) {
    const std::size_t end = std::min(text.find_first_of(kBlank, start), text.size());
    fields.push_back(text.substr(start, end - start));
    start = text.find_first_not_of(kBlank, end);
  }
  return fields;
}

std::ifstream open_for_reading(const std::string& path, std::string_view kind) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw DataFileError(fmt::format("{}: is a directory, not a {}", path, kind));
  }
  errno = 0;
  std::ifstream in(path);
  if (!in) {
    throw DataFileError(fmt::format(
        "{}: cannot open for reading: {}", path,
        errno != 0 ? std::generic_category().message(errno) : std::string("unknown error")));
  }
  return in;
}

}  // namespace flowarrest::engine::internal
