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

void write_all_and_sync(const std::filesystem::path& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw CheckpointError(fmt::format("{}: cannot create: {}", path.string(), std::strerror(errno)));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      throw CheckpointError(fmt::format("{}: write failed: {}", path.string(), std::strerror(errno)));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    throw CheckpointError(fmt::format("{}: fsync failed: {}", path.string(), std::strerror(errno)));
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
  internal::BinaryWriter header;
  for (char c : kMagic) header.put(c);
  header.put(kCheckpointFormatVersion);
  header.put(kByteOrderMark);
  header.put<std::uint64_t>(payload.size());
  header.put(internal::fnv1a64(payload));
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  write_all_and_sync(tmp, header.bytes() + payload);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw CheckpointError(fmt::format("{}: cannot rename into place: {}", path.string(), ec.message()));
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
  internal::BinaryReader r(bytes);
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
    const std::size_t header = bytes.size() - (bytes.size() >= size ? size : 0);
    if (bytes.size() < size || header != 32) throw refuse("truncated or padded (size mismatch)");
    std::string payload = bytes.substr(header);
    if (internal::fnv1a64(payload) != checksum) throw refuse("checksum mismatch (the file is corrupt)");
    return payload;
  } catch (const internal::TruncatedData&) {
    throw refuse("truncated header");
  }
}

}  // namespace flowarrest
