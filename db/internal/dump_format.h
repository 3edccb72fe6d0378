#pragma once
// The lines of a campaign dump:
//   -- flowarrest campaign dump, schema version 5, tables: campaigns runs ...
//   INSERT INTO campaigns VALUES(1,'quick','{...}',...);     one per row
//   -- end of flowarrest campaign dump: 1234 rows
// The last line tells a whole dump from one cut short at a line's end.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/internal/sql_literal.h"

namespace flowarrest::db::internal {

struct DumpHeader {
  int schema_version = 0;
  std::vector<std::string> tables;  // in the order their rows follow
};

std::string header_line(const DumpHeader& header);
// Throws std::invalid_argument saying what is wrong.
DumpHeader parse_header_line(std::string_view line);

std::string footer_line(std::int64_t rows);
// The row count of a footer line; nothing for any other line.
std::optional<std::int64_t> parse_footer_line(std::string_view line);

struct InsertLine {
  std::string table;
  std::vector<SqlValue> values;
};

// Appends the line, without its newline.
void append_insert_line(std::string& out, std::string_view table, const std::vector<SqlValue>& values);
// Throws std::invalid_argument saying what is wrong.
InsertLine parse_insert_line(std::string_view line);

}  // namespace flowarrest::db::internal
