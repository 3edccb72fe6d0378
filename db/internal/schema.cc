#include "db/internal/schema.h"

#include <SQLiteCpp/Exception.h>
#include <SQLiteCpp/Transaction.h>
#include <sqlite3.h>

#include "db/internal/migrations.h"
#include "db/internal/store_error.h"

namespace flowarrest::db::internal {
namespace {

// The marker in the SQLite file header (PRAGMA application_id): "FLAR".
constexpr int kApplicationId = 0x464C4152;

enum class FileKind { kEmpty, kFlowarrest, kForeign };

FileKind identify(SQLite::Database& db) {
  const int application_id = db.execAndGet("PRAGMA application_id").getInt();
  if (application_id == kApplicationId && db.tableExists("schema_migrations")) {
    return FileKind::kFlowarrest;
  }
  const bool no_objects = db.execAndGet("SELECT count(*) FROM sqlite_master").getInt() == 0;
  return application_id == 0 && no_objects ? FileKind::kEmpty : FileKind::kForeign;
}

// A file that is not SQLite at all shows up at the first statement, which is this one.
FileKind identify_or_refuse(SQLite::Database& db, const std::string& path) {
  try {
    return identify(db);
  } catch (const SQLite::Exception& e) {
    if (e.getErrorCode() == SQLITE_NOTADB) throw store_error(path, "not a flowarrest database");
    if (e.getErrorCode() == SQLITE_CANTOPEN) {
      throw store_error(path, std::string("cannot read: ") + e.what() +
                                  " (check the permissions of the file and its directory)");
    }
    throw;
  }
}

int applied_version(SQLite::Database& db) {
  if (!db.tableExists("schema_migrations")) return 0;
  return db.execAndGet("SELECT coalesce(max(version), 0) FROM schema_migrations").getInt();
}

void create_migration_log(SQLite::Database& db) {
  db.exec("PRAGMA application_id = " + std::to_string(kApplicationId));
  db.exec(R"sql(
    CREATE TABLE schema_migrations (
      version     INTEGER PRIMARY KEY,
      description TEXT NOT NULL,
      applied_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
    ))sql");
}

// The version is read again inside the write transaction: another process opening the same
// file at the same moment may have applied the step already.
void apply(SQLite::Database& db, const Migration& step) {
  SQLite::Transaction transaction(db, SQLite::TransactionBehavior::IMMEDIATE);
  const int version = applied_version(db);
  if (version >= step.version) return;
  if (version == 0) create_migration_log(db);
  db.exec(std::string(step.sql));
  SQLite::Statement log(db, "INSERT INTO schema_migrations (version, description) VALUES (?, ?)");
  log.bind(1, step.version);
  log.bind(2, std::string(step.description));
  log.exec();
  transaction.commit();
}

void refuse_unusable_version(int version, const std::string& path, bool writable) {
  const int ours = current_schema_version();
  if (version > ours) {
    throw store_error(path, "schema version " + std::to_string(version) +
                                " is newer than this build's " + std::to_string(ours));
  }
  if (version < ours && !writable) {
    throw store_error(path, "schema version " + std::to_string(version) + " is older than " +
                                "this build's " + std::to_string(ours) +
                                "; open it once for writing to migrate it");
  }
}

}  // namespace

int current_schema_version() { return migrations().back().version; }

int inspect_schema(SQLite::Database& db, const std::string& path, bool writable) {
  const FileKind kind = identify_or_refuse(db, path);
  if (kind == FileKind::kForeign) throw store_error(path, "not a flowarrest database");
  if (kind == FileKind::kEmpty && !writable) {
    throw store_error(path, "not a flowarrest database (empty)");
  }
  const int version = kind == FileKind::kEmpty ? 0 : applied_version(db);
  refuse_unusable_version(version, path, writable);
  return version;
}

void migrate_schema(SQLite::Database& db, int from_version) {
  for (const Migration& step : migrations()) {
    if (step.version > from_version) apply(db, step);
  }
}

}  // namespace flowarrest::db::internal
