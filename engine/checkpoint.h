#pragma once
// Checkpoint files: a versioned, checksummed envelope around an opaque payload, written
// atomically (temporary file, fsync, rename, fsync of the directory), so that a crash at any
// moment leaves either the old checkpoint or the new one, never a torn file.
//
// Layout: magic "FLOWARCK", format version (u32), byte-order mark (u32), payload size (u64),
// FNV-1a-64 of the payload (u64), payload. Checkpoints are for resuming on the same build and
// machine type; the byte-order mark refuses a file from a machine of the other endianness.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace flowarrest {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// 2: the run's payload also holds the last recorded sample (checkpoints at any step) and the
// outcome detector's bounded history. 4: the neighbour list's adapted candidate margin and
// the running mean of its selections' lengths.
inline constexpr std::uint32_t kCheckpointFormatVersion = 4;

// Throws CheckpointError naming the file when it cannot be written; the temporary file is then
// removed and a previous checkpoint at `path` stays as it was.
void write_checkpoint_file(const std::filesystem::path& path, const std::string& payload);
// Throws CheckpointError naming the file when it is missing, truncated, of another format
// version or byte order, or fails its checksum.
std::string read_checkpoint_file(const std::filesystem::path& path);

}  // namespace flowarrest
