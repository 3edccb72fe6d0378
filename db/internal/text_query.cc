#include "db/internal/text_query.h"

#include <charconv>
#include <memory>

#include "db/internal/store_error.h"

namespace flowarrest::db::internal {
namespace {

using StatementPtr = std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)>;

StatementPtr prepare(sqlite3* db, const std::string& path, const char* sql, const char** tail) {
  sqlite3_stmt* raw = nullptr;
  const int rc = sqlite3_prepare_v2(db, sql, -1, &raw, tail);
  StatementPtr statement(raw, sqlite3_finalize);
  if (rc != SQLITE_OK) throw store_error(path, std::string("query: ") + sqlite3_errmsg(db));
  return statement;
}

// What follows the first statement must be nothing but blanks, semicolons or comments,
// which SQLite prepares to no statement at all.
StatementPtr prepare_single(sqlite3* db, const std::string& path, const std::string& sql) {
  const char* tail = nullptr;
  StatementPtr statement = prepare(db, path, sql.c_str(), &tail);
  if (!statement) throw store_error(path, "query: no SQL statement given");
  while (tail && *tail) {
    if (prepare(db, path, tail, &tail)) {
      throw store_error(path, "query: only one SQL statement is allowed");
    }
  }
  return statement;
}

void bind_parameters(sqlite3_stmt* statement, const std::string& path,
                     const std::vector<std::string>& parameters) {
  const int expected = sqlite3_bind_parameter_count(statement);
  if (expected != static_cast<int>(parameters.size())) {
    throw store_error(path, "query: the SQL has " + std::to_string(expected) +
                                " parameter(s) but " + std::to_string(parameters.size()) +
                                " were given");
  }
  for (int i = 0; i < expected; ++i) {
    const std::string& value = parameters[static_cast<std::size_t>(i)];
    sqlite3_bind_text(statement, i + 1, value.data(), static_cast<int>(value.size()),
                      SQLITE_TRANSIENT);
  }
}

std::string shortest_round_trip(double value) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  return std::string(buffer, end);
}

std::string column_text(sqlite3_stmt* statement, int column) {
  switch (sqlite3_column_type(statement, column)) {
    case SQLITE_NULL:
      return "";
    case SQLITE_INTEGER:
      return std::to_string(sqlite3_column_int64(statement, column));
    case SQLITE_FLOAT:
      return shortest_round_trip(sqlite3_column_double(statement, column));
    default: {
      const auto* bytes = static_cast<const char*>(sqlite3_column_blob(statement, column));
      const auto size = static_cast<std::size_t>(sqlite3_column_bytes(statement, column));
      return bytes ? std::string(bytes, size) : std::string();
    }
  }
}

std::vector<std::string> column_names(sqlite3_stmt* statement) {
  std::vector<std::string> names;
  for (int i = 0; i < sqlite3_column_count(statement); ++i) {
    names.emplace_back(sqlite3_column_name(statement, i));
  }
  return names;
}

std::vector<std::string> current_row(sqlite3_stmt* statement) {
  std::vector<std::string> row;
  for (int i = 0; i < sqlite3_column_count(statement); ++i) {
    row.push_back(column_text(statement, i));
  }
  return row;
}

}  // namespace

Store::Table run_text_query(sqlite3* db, const std::string& path, const std::string& sql,
                            const std::vector<std::string>& parameters) {
  StatementPtr statement = prepare_single(db, path, sql);
  bind_parameters(statement.get(), path, parameters);
  Store::Table table;
  table.columns = column_names(statement.get());
  int rc;
  while ((rc = sqlite3_step(statement.get())) == SQLITE_ROW) {
    table.rows.push_back(current_row(statement.get()));
  }
  if (rc != SQLITE_DONE) throw store_error(path, std::string("query: ") + sqlite3_errmsg(db));
  return table;
}

}  // namespace flowarrest::db::internal
