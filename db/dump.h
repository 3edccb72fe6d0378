#pragma once
// A campaign database as text, to commit to git and restore on another machine: one SQL
// INSERT per row (internal/dump_format.h), deterministic (the same database gives the same
// bytes: tables in dependency order, rows by primary key, REAL values as the shortest text
// that reads back as the same double), so that successive dumps diff line by line. It holds
// every row of the data (campaigns with their configs, runs with their status, attempts and
// errors, memberships, results with their summaries, time series unless left out, critical
// values); what the database derives from them (the migration log, the run counts, the run
// durations) is rebuilt on restore. Run directories and checkpoints are not in it: a run
// that was running is run again by the next `campaign resume`.
#include <iosfwd>
#include <string>

#include "db/store.h"

namespace flowarrest::db {

// A dump that cannot be restored. The message names the dump file, and the line when there
// is one.
class DumpError : public StoreError {
 public:
  using StoreError::StoreError;
};

struct DumpOptions {
  bool timeseries = true;  // false: leave the time series out (most of a dump's size)
};

// Writes the dump of the database at db_path to `out`. Opens it read-only and reads it in one
// transaction: a consistent snapshot, also while a campaign manager writes it. Throws
// StoreError naming db_path for a database that cannot be read (as Store::open does); the
// caller checks `out` for write errors.
void dump_database(const std::string& db_path, std::ostream& out, const DumpOptions& options = {});

// Creates db_path, which must not exist, from the dump at dump_path: the schema at the dump's
// version, every row in one transaction, foreign keys checked, then the migrations to this
// build's version. Built under a temporary name beside db_path and given its name only once
// complete, so that nothing is at db_path after any failure. Throws DumpError for a dump that
// cannot be read or restored (malformed, cut short, of a newer schema, a statement that is not
// an INSERT into one of its tables, a row the schema refuses) and StoreError naming db_path
// when db_path exists or cannot be created.
void restore_database(const std::string& dump_path, const std::string& db_path);

}  // namespace flowarrest::db
