#pragma once
// Printing result tables for people (aligned columns), spreadsheets (CSV) and programs (JSON).
#include <ostream>
#include <string>
#include <vector>

namespace flowarrest::cli {

struct TextTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};

enum class TableFormat { kTable, kCsv, kJson };
// Throws std::invalid_argument for an unknown name.
TableFormat parse_table_format(const std::string& name);
void print_table(std::ostream& out, const TextTable& t, TableFormat format);

}  // namespace flowarrest::cli
