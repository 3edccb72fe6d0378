#pragma once
// A database file built under a temporary name beside its final one, and given that name
// only once complete: whatever fails on the way, nothing is left at the final path, nor
// beside it.
#include <string>

namespace flowarrest::db::internal {

class NewDatabaseFile {
 public:
  // Refuses (StoreError naming final_path) a final path that exists, or has a -wal file that
  // SQLite would replay into the new database, and a directory it cannot create a file in.
  explicit NewDatabaseFile(const std::string& final_path);
  ~NewDatabaseFile();  // removes the temporary file unless published
  NewDatabaseFile(const NewDatabaseFile&) = delete;
  NewDatabaseFile& operator=(const NewDatabaseFile&) = delete;

  const std::string& path() const { return temporary_path_; }
  // Gives the file its final name, refusing to replace a file that appeared there meanwhile.
  // The database must be closed.
  void publish();

 private:
  std::string final_path_, temporary_path_;
  bool published_ = false;
};

}  // namespace flowarrest::db::internal
