#include "db/internal/connection.h"

#include <SQLiteCpp/Exception.h>
#include <sqlite3.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "db/internal/schema.h"
#include "db/internal/store_error.h"

namespace flowarrest::db::internal {
namespace {

namespace fs = std::filesystem;

// Long enough to wait out the manager's short transactions.
constexpr int kBusyTimeoutMs = 5000;

// 64 MB of pages (SQLite's default is 2 MB): a campaign of 10^5 runs has some 20 MB of
// indexes, which planning inserts into at random (by hash) and every completion updates; with
// the default, each insertion reads back pages it evicted a moment before.
constexpr int kCachePages = -65536;  // negative: in KiB

// Checked before SQLite touches anything: it would quietly fall back to read-only access to a
// write-protected file, and create -wal and -shm files as write-protected as the database,
// which would then keep the store read-only after the file's permissions are restored.
void require_write_access(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm"}) {
    const std::string file = path + suffix;
    if (fs::exists(file) && ::access(file.c_str(), W_OK) != 0) {
      const std::string which = *suffix ? file + ": " : "";
      throw store_error(path, "cannot open for writing: " + which + std::strerror(errno));
    }
  }
  const fs::path file(path);
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (::access(dir.c_str(), W_OK) != 0) {
    throw store_error(path, std::string("cannot open for writing in its directory: ") +
                                std::strerror(errno) +
                                " (SQLite keeps its -wal and -shm files there)");
  }
}

bool on_read_only_filesystem(const std::string& path) {
  struct statvfs fs_info;
  return ::statvfs(path.c_str(), &fs_info) == 0 && (fs_info.f_flag & ST_RDONLY) != 0;
}

// A WAL database on a read-only filesystem cannot get its -shm file, so plain read-only
// opening fails; nothing can write there, so SQLite may treat the file as immutable.
std::string immutable_uri(const std::string& path) {
  std::string uri = "file:";
  for (char c : fs::absolute(path).string()) {
    if (c == '?' || c == '#' || c == '%') {
      static const char* hex = "0123456789ABCDEF";
      uri += '%';
      uri += hex[(c >> 4) & 0xF];
      uri += hex[c & 0xF];
    } else {
      uri += c;
    }
  }
  return uri + "?immutable=1";
}

SQLite::Database connect(const std::string& path, bool writable) {
  // A store is used by one thread at a time: no mutex around each of SQLite's calls.
  const int flags =
      (writable ? SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE : SQLite::OPEN_READONLY) | SQLite::OPEN_NOMUTEX;
  try {
    if (!writable && on_read_only_filesystem(path)) {
      return SQLite::Database(immutable_uri(path), flags | SQLite::OPEN_URI, kBusyTimeoutMs);
    }
    return SQLite::Database(path, flags, kBusyTimeoutMs);
  } catch (const SQLite::Exception& e) {
    throw store_error(path, std::string("cannot open: ") + e.what());
  }
}

// The last word on writability goes to SQLite itself, for what access() cannot see (a
// read-only mount seen through a writable directory entry, a lock another process holds).
void require_writable(SQLite::Database& db, const std::string& path) {
  if (sqlite3_db_readonly(db.getHandle(), "main") == 1) {
    throw store_error(path, "cannot open for writing: SQLite opened it read-only");
  }
  try {
    db.exec("BEGIN IMMEDIATE; ROLLBACK");
  } catch (const SQLite::Exception& e) {
    throw store_error(path, std::string("cannot open for writing: ") + e.what());
  }
}

}  // namespace

SQLite::Database open_database(const std::string& path, bool writable) {
  if (!writable && !fs::exists(path)) throw store_error(path, "no such database");
  inspect_file_header(path, writable);
  if (writable) require_write_access(path);
  return guarded(path, [&] {
    SQLite::Database db = connect(path, writable);
    // First, as SQLite reads the file only when the first statement is prepared.
    const int version = inspect_schema(db, path, writable);
    db.exec("PRAGMA foreign_keys = ON");
    db.exec("PRAGMA synchronous = NORMAL");
    db.exec("PRAGMA cache_size = " + std::to_string(kCachePages));
    if (writable) {
      require_writable(db, path);
      // Only now that the file is known to be ours: switching to WAL rewrites its header.
      db.exec("PRAGMA journal_mode = WAL");
      migrate_schema(db, version);
    }
    return db;
  });
}

}  // namespace flowarrest::db::internal
