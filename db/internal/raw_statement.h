#pragma once
// A prepared statement through SQLite's C interface, for reading many rows of many columns:
// at 10^5 rows of some 50 columns, SQLiteCpp's object per column read costs as much as
// SQLite's own reading of the rows.
#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Exception.h>
#include <sqlite3.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

namespace flowarrest::db::internal {

class RawStatement {
 public:
  RawStatement(const SQLite::Database& db, const std::string& sql) : db_(db.getHandle()), statement_(prepare(sql)) {}

  void bind(int index, double value) { check(sqlite3_bind_double(statement_.get(), index, value)); }
  void bind(int index, std::int64_t value) { check(sqlite3_bind_int64(statement_.get(), index, value)); }

  // The next row; false at the end.
  bool next() {
    const int rc = sqlite3_step(statement_.get());
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) throw SQLite::Exception(db_, rc);
    return false;
  }

  sqlite3_stmt* handle() const { return statement_.get(); }
  int column_count() const { return sqlite3_column_count(statement_.get()); }

  bool is_null(int column) const { return sqlite3_column_type(statement_.get(), column) == SQLITE_NULL; }
  double real(int column) const { return sqlite3_column_double(statement_.get(), column); }
  std::int64_t integer(int column) const { return sqlite3_column_int64(statement_.get(), column); }
  // NULL is a value not measured.
  double nullable(int column) const { return is_null(column) ? std::numeric_limits<double>::quiet_NaN() : real(column); }
  std::string_view text(int column) const {
    const auto* bytes = reinterpret_cast<const char*>(sqlite3_column_text(statement_.get(), column));
    return bytes ? std::string_view(bytes, static_cast<std::size_t>(sqlite3_column_bytes(statement_.get(), column)))
                 : std::string_view();
  }

 private:
  using Statement = std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)>;

  Statement prepare(const std::string& sql) const {
    sqlite3_stmt* raw = nullptr;
    const int rc = sqlite3_prepare_v2(db_, sql.c_str(), -1, &raw, nullptr);
    Statement statement(raw, sqlite3_finalize);
    if (rc != SQLITE_OK) throw SQLite::Exception(db_, rc);
    return statement;
  }
  void check(int rc) const {
    if (rc != SQLITE_OK) throw SQLite::Exception(db_, rc);
  }

  sqlite3* db_;
  Statement statement_;
};

}  // namespace flowarrest::db::internal
