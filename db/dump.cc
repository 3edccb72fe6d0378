#include "db/dump.h"

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Exception.h>
#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>
#include <sqlite3.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <ostream>

#include "db/internal/connection.h"
#include "db/internal/dump_format.h"
#include "db/internal/dumped_tables.h"
#include "db/internal/new_database_file.h"
#include "db/internal/raw_statement.h"
#include "db/internal/schema.h"
#include "db/internal/store_error.h"

namespace flowarrest::db {
namespace {

using internal::DumpHeader;
using internal::InsertLine;
using internal::SqlValue;

// The primary key's columns in key order, or the rowid for a table without a declared key.
std::string row_order(const SQLite::Database& db, const std::string& table) {
  SQLite::Statement s(db, "SELECT name FROM pragma_table_info(?) WHERE pk > 0 ORDER BY pk");
  s.bind(1, table);
  std::string order;
  while (s.executeStep()) order += (order.empty() ? "" : ", ") + s.getColumn(0).getString();
  return order.empty() ? "rowid" : order;
}

int column_count(const SQLite::Database& db, const std::string& table) {
  SQLite::Statement s(db, "SELECT count(*) FROM pragma_table_info(?)");
  s.bind(1, table);
  s.executeStep();
  return s.getColumn(0).getInt();
}

// Writes the table's rows and returns how many.
std::int64_t dump_rows(const SQLite::Database& db, const std::string& table, std::ostream& out) {
  internal::RawStatement rows(db, "SELECT * FROM " + table + " ORDER BY " + row_order(db, table));
  std::vector<SqlValue> values(static_cast<std::size_t>(rows.column_count()));
  std::string line;
  std::int64_t count = 0;
  while (rows.next()) {
    for (std::size_t k = 0; k < values.size(); ++k) values[k] = internal::column_value(rows.handle(), static_cast<int>(k));
    line.clear();
    internal::append_insert_line(line, table, values);
    line += '\n';
    out.write(line.data(), static_cast<std::streamsize>(line.size()));
    ++count;
  }
  return count;
}

// The dump's lines, numbered from 1, with a carriage return before the newline dropped (a
// checkout that converted line ends: a row's own carriage returns are spliced in as char(13)).
class DumpLines {
 public:
  explicit DumpLines(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (std::filesystem::is_directory(path)) throw DumpError(path + ": is a directory, not a dump");
    if (!in_) throw DumpError(path + ": cannot read: " + std::strerror(errno));
  }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) {
      if (in_.bad()) throw DumpError(path_ + ": cannot read: " + std::strerror(errno));
      return false;
    }
    ++number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  const std::string& path() const { return path_; }
  // An error at the line read last.
  DumpError error(const std::string& message) const {
    return DumpError(path_ + ":" + std::to_string(number_) + ": " + message);
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::int64_t number_ = 0;
};

DumpHeader read_header(DumpLines& lines) {
  std::string line;
  if (!lines.next(line)) throw DumpError(lines.path() + ": empty: not a flowarrest campaign dump");
  DumpHeader header;
  try {
    header = internal::parse_header_line(line);
  } catch (const std::invalid_argument& e) {
    throw lines.error(e.what());
  }
  const int ours = internal::current_schema_version();
  if (header.schema_version > ours) {
    throw lines.error("schema version " + std::to_string(header.schema_version) + " is newer than this build's " +
                      std::to_string(ours));
  }
  return header;
}

// The INSERT of each table the dump names, checked against the schema of its version.
class RowInserter {
 public:
  RowInserter(SQLite::Database& db, const DumpHeader& header, DumpLines& lines) : db_(db) {
    const std::vector<std::string> known = internal::dumped_tables(db);
    for (const std::string& table : header.tables) {
      if (std::find(known.begin(), known.end(), table) == known.end()) {
        throw lines.error("table '" + table + "' is not one a dump of schema version " +
                          std::to_string(header.schema_version) + " holds");
      }
      if (inserts_.count(table)) throw lines.error("table '" + table + "' is listed twice");
      const int columns = column_count(db, table);
      std::string sql = "INSERT INTO " + table + " VALUES (";
      for (int k = 0; k < columns; ++k) sql += k == 0 ? "?" : ", ?";
      inserts_.emplace(table, std::make_unique<internal::RawStatement>(db, sql + ")"));
    }
  }

  void insert(const InsertLine& row, const DumpLines& lines) {
    const auto found = inserts_.find(row.table);
    if (found == inserts_.end()) throw lines.error("INSERT INTO " + row.table + ": not a table the dump's header lists");
    sqlite3_stmt* statement = found->second->handle();
    const int columns = sqlite3_bind_parameter_count(statement);
    if (static_cast<int>(row.values.size()) != columns) {
      throw lines.error("INSERT INTO " + row.table + ": " + std::to_string(row.values.size()) + " values for its " +
                        std::to_string(columns) + " columns");
    }
    for (int k = 0; k < columns; ++k) internal::bind_sql_value(statement, k + 1, row.values[static_cast<std::size_t>(k)]);
    const int rc = sqlite3_step(statement);
    sqlite3_reset(statement);
    if (rc != SQLITE_DONE) throw lines.error("INSERT INTO " + row.table + ": " + sqlite3_errmsg(db_.getHandle()));
  }

 private:
  SQLite::Database& db_;
  std::map<std::string, std::unique_ptr<internal::RawStatement>> inserts_;
};

// Every row up to the last line, which must count them.
void insert_rows(SQLite::Database& db, const DumpHeader& header, DumpLines& lines) {
  RowInserter inserter(db, header, lines);
  std::string line;
  std::int64_t rows = 0;
  std::optional<std::int64_t> counted;
  while (lines.next(line)) {
    if (line.empty()) continue;
    if (counted) throw lines.error("more after the dump's last line");
    if ((counted = internal::parse_footer_line(line))) continue;
    InsertLine row;
    try {
      row = internal::parse_insert_line(line);
    } catch (const std::invalid_argument& e) {
      throw lines.error(e.what());
    }
    inserter.insert(row, lines);
    ++rows;
  }
  if (!counted) {
    throw lines.error("the dump ends without its last line ('" + internal::footer_line(rows) +
                      "'): it was cut short");
  }
  if (*counted != rows) {
    throw lines.error("the dump holds " + std::to_string(rows) + " rows where its last line counts " +
                      std::to_string(*counted));
  }
}

}  // namespace

void dump_database(const std::string& db_path, std::ostream& out, const DumpOptions& options) {
  SQLite::Database db = internal::open_database(db_path, false);
  internal::guarded(db_path, [&] {
    SQLite::Transaction snapshot(db);  // deferred: a read transaction, rolled back at the end
    DumpHeader header{internal::current_schema_version(), internal::dumped_tables(db)};
    if (!options.timeseries) std::erase(header.tables, "timeseries");
    out << internal::header_line(header) << '\n';
    std::int64_t rows = 0;
    for (const std::string& table : header.tables) rows += dump_rows(db, table, out);
    out << internal::footer_line(rows) << '\n';
  });
}

void restore_database(const std::string& dump_path, const std::string& db_path) {
  DumpLines lines(dump_path);
  const DumpHeader header = read_header(lines);
  internal::NewDatabaseFile file(db_path);
  internal::guarded(db_path, [&] {
    SQLite::Database db(file.path(), SQLite::OPEN_READWRITE);
    db.exec("PRAGMA foreign_keys = ON");
    internal::migrate_schema(db, 0, header.schema_version);
    SQLite::Transaction transaction(db, SQLite::TransactionBehavior::IMMEDIATE);
    insert_rows(db, header, lines);
    transaction.commit();
    internal::migrate_schema(db, header.schema_version);
  });
  file.publish();
}

}  // namespace flowarrest::db
