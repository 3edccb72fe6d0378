#include "campaign/run_identity.h"

#include <fmt/format.h>

#include "engine/checksum.h"
#include "engine/run_config.h"
#include "engine/version.h"

namespace flowarrest {

std::string canonical_run_config(const nlohmann::json& spec, const std::string& file) {
  nlohmann::json resolved = to_json(parse_run_config(spec.dump(), file));
  resolved.erase("checkpoint_every");
  resolved.erase("checkpoint_every_seconds");
  // A child run is its parent's final state, not where that state lies: a campaign moved to
  // another disk keeps its runs.
  if (resolved["start"]["kind"] == "run") resolved["start"].erase("path");
  return resolved.dump();  // nlohmann::json keeps object keys sorted
}

std::string run_hash(const nlohmann::json& spec, const std::string& file) {
  return fmt::format("{:016x}", fnv1a64(canonical_run_config(spec, file) + "\n" + kEngineVersion));
}

}  // namespace flowarrest
