#pragma once
// Cell text shared by the tables' renderers (reports and the campaign commands).
#include <optional>
#include <string>

namespace flowarrest::reports {

std::string csv_field(const std::string& s);        // quoted when it holds , " or a newline
std::string markdown_escape(const std::string& s);  // | escaped
std::string full_precision(double v);               // round-trip ("{:.17g}")
std::string full_precision_or_empty(const std::optional<double>& v);  // the same, or "" for none

}  // namespace flowarrest::reports
