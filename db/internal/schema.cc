#include "db/internal/schema.h"

#include <SQLiteCpp/Exception.h>
#include <SQLiteCpp/Transaction.h>
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

#include "db/internal/migrations.h"
#include "db/internal/store_error.h"

namespace flowarrest::db::internal {
namespace {

// The marker in the SQLite file header (PRAGMA application_id): "FLAR".
constexpr int kApplicationId = 0x464C4152;

enum class FileKind { kEmpty, kFlowarrest, kForeign };

// The fields of SQLite's 100-byte file header that tell whether a file can be ours.
struct FileHeader {
  std::string bytes;
  std::uint32_t word(std::size_t at) const {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(bytes[at + k]);
    return v;
  }
  bool is_sqlite() const { return bytes.size() == 100 && bytes.compare(0, 16, std::string("SQLite format 3\0", 16)) == 0; }
  std::uint32_t page_size() const {
    const std::uint32_t size = static_cast<unsigned char>(bytes[16]) << 8 | static_cast<unsigned char>(bytes[17]);
    return size == 1 ? 65536 : size;
  }
  std::uint32_t application_id() const { return word(68); }
  std::uint32_t user_version() const { return word(60); }
  // The page count SQLite trusts: recorded by every SQLite since 3.7.0, valid while the
  // change counter matches its version-valid-for number; 0 when not valid.
  std::uint32_t page_count() const { return word(24) == word(92) ? word(28) : 0; }
};

FileHeader read_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  FileHeader h{std::string(100, '\0')};
  in.read(h.bytes.data(), 100);
  h.bytes.resize(static_cast<std::size_t>(in.gcount()));
  return h;
}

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

// The schema version is in the header too, so that a newer file is refused before SQLite opens it.
void record_version_in_header(SQLite::Database& db, int version) {
  db.exec("PRAGMA user_version = " + std::to_string(version));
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
  record_version_in_header(db, step.version);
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

void inspect_file_header(const std::string& path, bool writable) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw store_error(path, "is a directory, not a database");
  if (!fs::exists(path, ec)) return;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return;  // SQLite names what is wrong with it
  if (size == 0) {
    if (!writable) throw store_error(path, "not a flowarrest database (empty)");
    return;
  }
  const FileHeader header = read_header(path);
  if (!header.is_sqlite()) throw store_error(path, "not a flowarrest database");
  // With a -wal beside it, the file may be behind its WAL, which SQLite reads with it: a
  // database a manager has just created and still writes has its marker in the WAL only.
  const bool behind_its_wal = fs::exists(path + "-wal", ec);
  // An SQLite file without the marker may be an empty one, which opening for writing makes a
  // flowarrest database, or one whose marker is in its WAL (SQLite tells both, from its
  // schema); anything else is another's.
  const std::uint32_t marker = header.application_id();
  const bool ours = marker == static_cast<std::uint32_t>(kApplicationId);
  if (!ours && !((writable || behind_its_wal) && marker == 0)) throw store_error(path, "not a flowarrest database");
  if (!behind_its_wal) {
    const std::uint64_t pages = header.page_count(), page_size = header.page_size();
    if (pages * page_size > size) {
      throw store_error(path, "truncated: " + std::to_string(size) + " bytes, where its header records " +
                                  std::to_string(pages) + " pages of " + std::to_string(page_size) + " bytes");
    }
  }
  if (ours && header.user_version() > static_cast<std::uint32_t>(current_schema_version())) {
    refuse_unusable_version(static_cast<int>(header.user_version()), path, writable);
  }
}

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

void migrate_schema(SQLite::Database& db, int from_version, int to_version) {
  for (const Migration& step : migrations()) {
    if (step.version > from_version && step.version <= to_version) apply(db, step);
  }
}

}  // namespace flowarrest::db::internal
