#include "engine/final_state.h"

#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/checkpoint.h"
#include "engine/internal/binary_io.h"
#include "engine/simulation.h"
#include "engine/version.h"

namespace flowarrest {

namespace fs = std::filesystem;

namespace {

// Tells a final state from a checkpoint, which shares its envelope.
constexpr const char* kPayloadKind = "flowarrest final state";

bool path_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// Why a run directory without a final state has none.
std::string missing_reason(const fs::path& run_dir) {
  fs::path partial = run_dir;
  partial += ".partial";
  if (!path_exists(run_dir)) {
    if (path_exists(partial)) {
      return fmt::format("{}: the run has not finished ({} holds it: resume it first)", run_dir.string(),
                         partial.string());
    }
    return fmt::format("{}: no such run directory", run_dir.string());
  }
  std::ifstream summary(run_dir / "summary.json");
  if (!summary) return fmt::format("{}: not a run's output directory (no summary.json)", run_dir.string());
  const auto j = nlohmann::json::parse(summary, nullptr, /*allow_exceptions=*/false);
  if (j.is_object() && j.value("status", "") == "failed") {
    return fmt::format("{}: the run failed ({}), and a failed run leaves no final state", run_dir.string(),
                       j.value("failure", "see its summary.json"));
  }
  return fmt::format("{}: holds no {} (the run was written by an engine older than {})", run_dir.string(),
                     kFinalStateFileName, kEngineVersion);
}

}  // namespace

void write_final_state(const fs::path& dir, const std::string& resolved_config, const Simulation& sim) {
  engine::internal::BinaryWriter state;
  sim.save(state);
  engine::internal::BinaryWriter w;
  w.put_string(kPayloadKind);
  w.put_string(kEngineVersion);
  w.put_string(resolved_config);
  w.put_string(state.bytes());
  write_checkpoint_file(dir / kFinalStateFileName, w.bytes());
}

FinalState read_final_state(const fs::path& run_dir) {
  const fs::path path = run_dir / kFinalStateFileName;
  if (!path_exists(path)) throw RunStartError(missing_reason(run_dir));
  std::string payload;
  try {
    payload = read_checkpoint_file(path);
  } catch (const CheckpointError& e) {
    throw RunStartError(e.what());
  }
  engine::internal::BinaryReader r(payload);
  FinalState s;
  try {
    if (r.get_string() != kPayloadKind) throw RunStartError(fmt::format("{}: not a final state", path.string()));
    s.engine_version = r.get_string();
    s.parent_config = r.get_string();
    s.simulation = r.get_string();
    if (!r.at_end()) throw engine::internal::TruncatedData("trailing data");
  } catch (const engine::internal::TruncatedData& e) {
    throw RunStartError(fmt::format("{}: not a final state ({})", path.string(), e.what()));
  }
  if (s.engine_version != kEngineVersion) {
    throw RunStartError(fmt::format("{}: written by engine {}, this is {}: a child continues its parent on the same engine",
                                    path.string(), s.engine_version, kEngineVersion));
  }
  s.checksum = fmt::format("{:016x}", engine::internal::fnv1a64(payload));
  return s;
}

}  // namespace flowarrest
