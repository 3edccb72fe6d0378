#include "cli/table_format.h"

#include "reports/table_text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>

namespace flowarrest::cli {

TableFormat parse_table_format(const std::string& name) {
  if (name == "table") return TableFormat::kTable;
  if (name == "csv") return TableFormat::kCsv;
  if (name == "json") return TableFormat::kJson;
  throw std::invalid_argument("--format must be table, csv or json (got '" + name + "')");
}

namespace {

using reports::csv_field;

// For reading, not for round trips: long numbers are shortened to 6 significant digits.
std::string readable(const std::string& cell) {
  if (cell.size() <= 10) return cell;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (!end || *end != '\0') return cell;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

void print_aligned(std::ostream& out, const TextTable& raw) {
  TextTable t{raw.columns, {}};
  t.rows.reserve(raw.rows.size());
  for (const auto& row : raw.rows) {
    std::vector<std::string> cells;
    cells.reserve(row.size());
    for (const auto& c : row) cells.push_back(readable(c));
    t.rows.push_back(std::move(cells));
  }
  std::vector<std::size_t> width(t.columns.size());
  for (std::size_t k = 0; k < t.columns.size(); ++k) width[k] = t.columns[k].size();
  for (const auto& row : t.rows)
    for (std::size_t k = 0; k < row.size() && k < width.size(); ++k) width[k] = std::max(width[k], row[k].size());
  // Each line built whole and written once: a query can print 10^4 rows of some 35 cells.
  std::string text;
  auto line = [&](const std::vector<std::string>& cells) {
    text.clear();
    for (std::size_t k = 0; k < cells.size(); ++k) {
      text += cells[k];
      text.append(width[k] - cells[k].size() + (k + 1 < cells.size() ? 2 : 0), ' ');
    }
    text += '\n';
    out << text;
  };
  line(t.columns);
  std::vector<std::string> rule;
  for (std::size_t w : width) rule.push_back(std::string(w, '-'));
  line(rule);
  for (const auto& row : t.rows) line(row);
}

// Numbers stay numbers in JSON; empty cells (SQL NULL) become null.
nlohmann::json json_value(const std::string& cell) {
  if (cell.empty()) return nullptr;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end && *end == '\0' && std::isfinite(v)) return v;
  return cell;
}

}  // namespace

void print_table(std::ostream& out, const TextTable& t, TableFormat format) {
  switch (format) {
    case TableFormat::kTable:
      return print_aligned(out, t);
    case TableFormat::kCsv:
      for (std::size_t k = 0; k < t.columns.size(); ++k) out << (k ? "," : "") << csv_field(t.columns[k]);
      out << "\n";
      for (const auto& row : t.rows) {
        for (std::size_t k = 0; k < row.size(); ++k) out << (k ? "," : "") << csv_field(row[k]);
        out << "\n";
      }
      return;
    case TableFormat::kJson: {
      nlohmann::json rows = nlohmann::json::array();
      for (const auto& row : t.rows) {
        nlohmann::json r = nlohmann::json::object();
        for (std::size_t k = 0; k < row.size() && k < t.columns.size(); ++k) r[t.columns[k]] = json_value(row[k]);
        rows.push_back(r);
      }
      out << rows.dump(2) << "\n";
      return;
    }
  }
}

}  // namespace flowarrest::cli
