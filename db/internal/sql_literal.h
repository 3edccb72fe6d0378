#pragma once
// SQL literals as a dump writes them and reads them back, exactly: NULL, integers, REAL values
// as the shortest text that reads back as the same double (always with a '.' or an exponent,
// so that they read back as REAL; 1e999 and -1e999 for the infinities), text in single quotes
// with '' for a quote and newlines, carriage returns and NUL bytes spliced in as char(N) (so
// that a row stays on one line), and blobs as X'hex'. Every line is SQL that SQLite reads as
// these same values.
#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace flowarrest::db::internal {

struct SqlValue {
  enum class Kind { kNull, kInteger, kReal, kText, kBlob };
  Kind kind = Kind::kNull;
  std::int64_t integer = 0;
  double real = 0;
  std::string bytes;  // text or blob
};

// The value in a column of the current row.
SqlValue column_value(sqlite3_stmt* statement, int column);

void append_sql_literal(std::string& out, const SqlValue& value);

// Reads one literal at the start of `text` and moves `text` past it. Throws
// std::invalid_argument saying what is there instead.
SqlValue parse_sql_literal(std::string_view& text);

// Binds the value to a parameter; returns SQLite's result code.
int bind_sql_value(sqlite3_stmt* statement, int index, const SqlValue& value);

}  // namespace flowarrest::db::internal
