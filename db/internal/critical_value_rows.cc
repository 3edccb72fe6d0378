#include "db/internal/critical_value_rows.h"

#include <SQLiteCpp/Column.h>
#include <SQLiteCpp/Statement.h>

#include "db/internal/nullable.h"

namespace flowarrest::db::internal {
namespace {

constexpr const char* kInsert =
    "INSERT INTO critical_values (campaign_id, mu_s, pressure, n, method, name, value, error, bound, note,"
    " low68, high68, low95, high95, settings) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";

constexpr const char* kSelect =
    "SELECT mu_s, pressure, n, name, value, error, bound, note, method, low68, high68, low95, high95, settings"
    " FROM critical_values WHERE campaign_id = ? ORDER BY id";

void bind_record(SQLite::Statement& insert, std::int64_t campaign_id, const CriticalValueRecord& v) {
  insert.bind(1, campaign_id);
  insert.bind(2, v.mu_s);
  insert.bind(3, v.pressure);
  insert.bind(4, v.n);
  insert.bind(5, v.method);
  insert.bind(6, v.name);
  bind_optional(insert, 7, v.value);
  insert.bind(8, v.error);
  insert.bind(9, v.bound);
  insert.bind(10, v.note);
  bind_optional(insert, 11, v.low68);
  bind_optional(insert, 12, v.high68);
  bind_optional(insert, 13, v.low95);
  bind_optional(insert, 14, v.high95);
  insert.bind(15, v.settings);
}

CriticalValueRecord read_record(const SQLite::Statement& s) {
  CriticalValueRecord v;
  v.mu_s = s.getColumn(0).getDouble();
  v.pressure = s.getColumn(1).getDouble();
  v.n = s.getColumn(2).getInt64();
  v.name = s.getColumn(3).getString();
  v.value = optional_double(s, 4);
  v.error = s.getColumn(5).getDouble();
  v.bound = s.getColumn(6).getString();
  v.note = s.getColumn(7).getString();
  v.method = s.getColumn(8).getString();
  v.low68 = optional_double(s, 9);
  v.high68 = optional_double(s, 10);
  v.low95 = optional_double(s, 11);
  v.high95 = optional_double(s, 12);
  v.settings = s.getColumn(13).getString();
  return v;
}

}  // namespace

void replace_critical_value_rows(SQLite::Database& db, std::int64_t campaign_id,
                                 const std::vector<CriticalValueRecord>& values) {
  SQLite::Statement clear(db, "DELETE FROM critical_values WHERE campaign_id = ?");
  clear.bind(1, campaign_id);
  clear.exec();
  SQLite::Statement insert(db, kInsert);
  for (const CriticalValueRecord& v : values) {
    bind_record(insert, campaign_id, v);
    insert.exec();
    insert.reset();
  }
}

std::vector<CriticalValueRecord> select_critical_value_rows(const SQLite::Database& db, std::int64_t campaign_id) {
  SQLite::Statement s(db, kSelect);
  s.bind(1, campaign_id);
  std::vector<CriticalValueRecord> values;
  while (s.executeStep()) values.push_back(read_record(s));
  return values;
}

}  // namespace flowarrest::db::internal
