#pragma once
// NULL in the database is an absent value: an empty optional, or NaN for a measured value
// (SQLite itself stores a bound NaN as NULL).
#include <SQLiteCpp/Column.h>
#include <SQLiteCpp/Statement.h>

#include <limits>
#include <optional>

namespace flowarrest::db::internal {

inline double nullable_double(const SQLite::Statement& s, int column) {
  return s.isColumnNull(column) ? std::numeric_limits<double>::quiet_NaN()
                                : s.getColumn(column).getDouble();
}

inline std::optional<double> optional_double(const SQLite::Statement& s, int column) {
  if (s.isColumnNull(column)) return std::nullopt;
  return s.getColumn(column).getDouble();
}

inline void bind_optional(SQLite::Statement& s, int index, const std::optional<double>& value) {
  if (value) {
    s.bind(index, *value);
  } else {
    s.bind(index);
  }
}

}  // namespace flowarrest::db::internal
