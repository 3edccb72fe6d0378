#include "reports/table_text.h"

#include <fmt/format.h>

namespace flowarrest::reports {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string markdown_escape(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string full_precision(double v) { return fmt::format("{:.17g}", v); }

std::string full_precision_or_empty(const std::optional<double>& v) { return v ? full_precision(*v) : std::string(); }

}  // namespace flowarrest::reports
