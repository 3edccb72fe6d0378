#pragma once
// Rows of the critical_values table as CriticalValueRecords.
#include <SQLiteCpp/Database.h>

#include <cstdint>
#include <vector>

#include "db/records.h"

namespace flowarrest::db::internal {

// Inside the caller's transaction: the campaign's rows become `values`, in that order.
void replace_critical_value_rows(SQLite::Database& db, std::int64_t campaign_id,
                                 const std::vector<CriticalValueRecord>& values);

// In the order they were written.
std::vector<CriticalValueRecord> select_critical_value_rows(const SQLite::Database& db, std::int64_t campaign_id);

}  // namespace flowarrest::db::internal
