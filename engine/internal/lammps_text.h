#pragma once
// Text helpers shared by the LAMMPS readers (lammps_data.cc, lammps_dump.cc). Internal: not
// part of the engine's interface.
#include <charconv>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace flowarrest::engine::internal {

// The characters LAMMPS treats as blanks between fields.
inline constexpr std::string_view kBlank = " \t\r\v\f";

// `text` without leading and trailing blanks.
std::string_view trim(std::string_view text);

// The blank-separated fields of `text`, as views into it.
std::vector<std::string_view> split_fields(std::string_view text);

// The whole of `text` as a Number, or nothing when any of it is not part of the number.
// std::from_chars is locale-independent and round-trips every double, but does not take the
// leading '+' that hand-written files sometimes carry, so one is dropped first. When `error`
// is given it receives from_chars's error code (result_out_of_range for an overflow).
template <typename Number>
std::optional<Number> parse_whole(std::string_view text, std::errc* error = nullptr) {
  if (text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+') {
    text.remove_prefix(1);
  }
  Number value{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != nullptr) *error = ec;
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

// Opens `path` for reading; throws DataFileError "<path>: is a directory, not a <kind>" or
// "<path>: cannot open for reading: <reason>".
std::ifstream open_for_reading(const std::string& path, std::string_view kind);

}  // namespace flowarrest::engine::internal
