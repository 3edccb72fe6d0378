#include "db/internal/new_database_file.h"

#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "db/internal/store_error.h"

namespace flowarrest::db::internal {
namespace {

namespace fs = std::filesystem;

void refuse_existing(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec) || fs::is_symlink(path, ec)) {
    throw store_error(path, "already exists; a restore makes a new database: name a file that does not exist");
  }
  if (fs::exists(path + "-wal", ec)) {
    throw store_error(path, "a " + path + "-wal is beside it, which SQLite would read into the new database: remove it first");
  }
}

// mkstemp's file is for its owner alone; a database gets the mode any new file would.
void give_usual_mode(int fd) {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  (void)::fchmod(fd, 0666 & ~mask);
}

// Without replacing a file of that name: rename where the file system can refuse to replace,
// else a hard link (refused when the name exists) and the old name removed.
int rename_without_replacing(const std::string& from, const std::string& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return -1;
  if (::link(from.c_str(), to.c_str()) != 0) return -1;
  ::unlink(from.c_str());
  return 0;
}

}  // namespace

NewDatabaseFile::NewDatabaseFile(const std::string& final_path) : final_path_(final_path) {
  refuse_existing(final_path);
  std::vector<char> name(final_path.begin(), final_path.end());
  const std::string suffix = ".restoring-XXXXXX";
  name.insert(name.end(), suffix.begin(), suffix.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw store_error(final_path, std::string("cannot create it: ") + std::strerror(errno));
  give_usual_mode(fd);
  ::close(fd);
  temporary_path_ = name.data();
}

NewDatabaseFile::~NewDatabaseFile() {
  if (published_) return;
  for (const char* suffix : {"", "-journal", "-wal", "-shm"}) ::unlink((temporary_path_ + suffix).c_str());
}

void NewDatabaseFile::publish() {
  if (rename_without_replacing(temporary_path_, final_path_) != 0) {
    if (errno == EEXIST) refuse_existing(final_path_);
    throw store_error(final_path_, std::string("cannot give the new database its name: ") + std::strerror(errno));
  }
  published_ = true;
}

}  // namespace flowarrest::db::internal
