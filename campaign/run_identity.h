#pragma once
// A run's identity: the hash of its canonical config (the resolved run config with sorted
// keys, every default filled in) plus the engine version. Two specs that resolve to the same
// run share one identity, so a campaign never runs the same run twice. Settings that change
// only how a run is carried out, not its results (checkpoint cadence), are left out, and so is
// where a child run's parent lies: its final state's checksum identifies it.
#include <nlohmann/json.hpp>
#include <string>

namespace flowarrest {

// Throws ConfigError (naming `file`) when the spec is not a valid run config.
std::string canonical_run_config(const nlohmann::json& spec, const std::string& file);
std::string run_hash(const nlohmann::json& spec, const std::string& file);

}  // namespace flowarrest
