#pragma once
// A finished run's final state, DIR/final_state.bin: what a child run starts from
// ("start": {"kind": "run", "path": DIR}). It holds the whole dynamical state (particles and
// spins, the cell and its momentum, the contact history, the neighbour list's state), so that
// a child continues its parent bit for bit, and the parent's resolved config, so that a child
// can check that it continues the same material.
//
// Written in the checkpoint envelope (versioned, checksummed, written atomically). The
// envelope's checksum of the payload is the parent's identity as its children record it: it
// covers the parent's config, which for a child itself names its own parent, so a lineage is
// identified back to its first run.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace flowarrest {

class Simulation;

inline constexpr const char* kFinalStateFileName = "final_state.bin";

// A run directory that cannot be started from: missing, unfinished, failed, of another engine
// or corrupt. The message names the directory and says why.
class RunStartError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FinalState {
  std::string checksum;        // 16 hex digits: FNV-1a-64 of the payload
  std::string engine_version;  // of the engine that wrote it
  std::string parent_config;   // the parent's resolved config, as JSON text
  std::string simulation;      // Simulation::save's bytes
};

// Writes dir/final_state.bin. Throws CheckpointError when it cannot be written.
void write_final_state(const std::filesystem::path& dir, const std::string& resolved_config,
                       const Simulation& sim);
// Reads run_dir/final_state.bin; throws RunStartError.
FinalState read_final_state(const std::filesystem::path& run_dir);

}  // namespace flowarrest
