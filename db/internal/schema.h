#pragma once
// Recognising a flowarrest database and bringing its schema up to this build's version.
#include <SQLiteCpp/Database.h>

#include <string>

namespace flowarrest::db::internal {

// The version the last migration of this build produces.
int current_schema_version();

// Refuses, from the file's header alone and before SQLite opens it, what can be told there: a
// directory, a file that is not SQLite, another application's database, a truncated file, a
// schema newer than this build's (in user_version), and without `writable` an empty file. SQLite
// would create -wal and -shm files beside a WAL database just to read it, and a read-only
// connection leaves them behind. A missing file passes (opening for writing creates it).
void inspect_file_header(const std::string& path, bool writable);

// The schema version of a flowarrest database, 0 for an empty file. Refuses (StoreError
// naming `path`) a file that is not a flowarrest database or whose schema is newer than this
// build's; without `writable`, also an empty file or an older schema, which only migration
// could make usable. Changes nothing.
int inspect_schema(SQLite::Database& db, const std::string& path, bool writable);

// Applies the migrations after `from_version` up to `to_version`, one transaction each.
void migrate_schema(SQLite::Database& db, int from_version, int to_version = current_schema_version());

}  // namespace flowarrest::db::internal
