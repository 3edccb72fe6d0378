#include "engine/checkpoint.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "engine/internal/binary_io.h"

namespace flowarrest {

namespace {

constexpr char kMagic[8] = {'F', 'L', 'O', 'W', 'A', 'R', 'C', 'K'};
constexpr std::uint32_t kByteOrderMark = 0x01020304;

// Writes and fsyncs the file; on any failure the descriptor is closed, the file removed and
// a CheckpointError thrown.
void write_all_and_sync(const std::filesystem::path& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw CheckpointError(fmt::format("{}: cannot create: {}", path.string(), std::strerror(errno)));
  auto fail = [&](const char* what, int error) {
    ::close(fd);
    ::unlink(path.c_str());
    return CheckpointError(fmt::format("{}: {}: {}", path.string(), what, std::strerror(error)));
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw fail("write failed", errno);
    if (n == 0) throw fail("write failed", ENOSPC);
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) throw fail("fsync failed", errno);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(path.c_str());
    throw CheckpointError(fmt::format("{}: close failed: {}", path.string(), std::strerror(error)));
  }
}

void sync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: the rename itself is atomic
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_checkpoint_file(const std::filesystem::path& path, const std::string& payload) {
  engine::internal::BinaryWriter header;
  for (char c : kMagic) header.put(c);
  header.put(kCheckpointFormatVersion);
  header.put(kByteOrderMark);
  header.put<std::uint64_t>(payload.size());
  header.put(engine::internal::fnv1a64(payload));
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  write_all_and_sync(tmp, header.bytes() + payload);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw CheckpointError(fmt::format("{}: cannot rename into place: {}", path.string(), ec.message()));
  }
  sync_directory(path.parent_path());
}

std::string read_checkpoint_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(fmt::format("{}: cannot open the checkpoint", path.string()));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  auto refuse = [&](const std::string& why) {
    return CheckpointError(fmt::format("{}: refusing the checkpoint: {}", path.string(), why));
  };
  engine::internal::BinaryReader r(bytes);
  try {
    for (char c : kMagic) {
      if (r.get<char>() != c) throw refuse("not a flowarrest checkpoint");
    }
    const auto version = r.get<std::uint32_t>();
    if (version != kCheckpointFormatVersion) {
      throw refuse(fmt::format("format version {} (this build reads {})", version, kCheckpointFormatVersion));
    }
    if (r.get<std::uint32_t>() != kByteOrderMark) throw refuse("written on a machine of the other byte order");
    const auto size = r.get<std::uint64_t>();
    const auto checksum = r.get<std::uint64_t>();
    // The 32 header bytes have been read, so bytes.size() >= 32.
    constexpr std::size_t kHeaderBytes = 32;
    if (bytes.size() - kHeaderBytes != size) throw refuse("truncated or padded (size mismatch)");
    std::string payload = bytes.substr(kHeaderBytes);
    if (engine::internal::fnv1a64(payload) != checksum) throw refuse("checksum mismatch (the file is corrupt)");
    return payload;
  } catch (const engine::internal::TruncatedData&) {
    throw refuse("truncated header");
  }
}

}  // namespace flowarrest
