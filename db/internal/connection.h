#pragma once
// Opening the database file: refusing what is not usable, then configuring the connection
// and bringing the schema up to date.
#include <SQLiteCpp/Database.h>

#include <string>

namespace flowarrest::db::internal {

// A connection with foreign keys on, a busy timeout and synchronous = NORMAL, to a flowarrest
// database at this build's schema version. With `writable`, creates the file when missing,
// migrates an older schema and switches to WAL; without it, opens with SQLITE_OPEN_READONLY
// and changes nothing. Throws StoreError naming `path`.
SQLite::Database open_database(const std::string& path, bool writable);

}  // namespace flowarrest::db::internal
