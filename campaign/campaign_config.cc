#include "campaign/campaign_config.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/json_object_reader.h"
#include "engine/run_config.h"

namespace flowarrest {

using nlohmann::json;

namespace {

// Fields the sweep owns: a base that sets them would be silently overridden.
void reject_swept_fields(const json& base, const std::string& file) {
  for (const char* key : {"N", "seed", "duration_tc", "steps"}) {
    if (base.contains(key)) {
      throw ConfigError(file, std::string("base.") + key, "is set by the campaign (sweep or duration_tc), not by the base");
    }
  }
  if (base.contains("contact") && base["contact"].is_object() && base["contact"].contains("mu_s")) {
    throw ConfigError(file, "base.contact.mu_s", "is set by sweep.mu_s");
  }
  if (base.contains("protocol") && base["protocol"].is_object()) {
    for (const char* key : {"pressure", "stress_ratio"}) {
      if (base["protocol"].contains(key)) {
        throw ConfigError(file, std::string("base.protocol.") + key, "is set by the sweep");
      }
    }
    if (base["protocol"].value("kind", "stress") != "stress") {
      throw ConfigError(file, "base.protocol.kind", "must be \"stress\" in a campaign");
    }
  }
}

// Runs execute in their own directories: a relative data-file start must be made absolute,
// relative to the campaign file, as it is for run configs.
void anchor_data_file(json& base, const std::string& file) {
  if (!base.contains("start") || !base["start"].is_object()) return;
  json& start = base["start"];
  if (start.value("kind", "") != "data_file" || !start.contains("path") || !start["path"].is_string()) return;
  const std::filesystem::path p(start["path"].get<std::string>());
  start["path"] = std::filesystem::absolute(std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

SweepSpec parse_sweep(const json* node, const std::string& file) {
  SweepSpec s;
  if (!node) return s;
  JsonObjectReader r(*node, file, "sweep");
  s.mu_s = r.numbers("mu_s", s.mu_s);
  s.stress_ratio = r.numbers("stress_ratio", s.stress_ratio);
  s.pressure = r.numbers("pressure", s.pressure);
  s.n = r.integers("N", s.n);
  s.seeds = static_cast<int>(r.integer("seeds", s.seeds));
  r.reject_unknown();
  for (double m : s.mu_s) r.require(m >= 0, "mu_s", "must be >= 0");
  for (double x : s.stress_ratio) r.require(x >= 0, "stress_ratio", "must be >= 0");
  for (double p : s.pressure) r.require(p > 0, "pressure", "must be positive");
  for (long n : s.n) r.require(n >= 2, "N", "must be at least 2");
  r.require(s.seeds >= 1, "seeds", "must be at least 1");
  return s;
}

RefinementSpec parse_refinement(const json* node, const std::string& file) {
  RefinementSpec s;
  if (!node) return s;
  JsonObjectReader r(*node, file, "refinement");
  s.tolerance = r.number("tolerance", s.tolerance);
  s.seeds = static_cast<int>(r.integer("seeds", s.seeds));
  s.max_points = static_cast<int>(r.integer("max_points", s.max_points));
  r.reject_unknown();
  r.require(s.tolerance > 0, "tolerance", "must be positive");
  r.require(s.seeds >= 1, "seeds", "must be at least 1");
  r.require(s.max_points >= 0, "max_points", "must be >= 0 (0 disables refinement)");
  return s;
}

ExecutorSpec parse_executor(const json* node, const std::string& file) {
  ExecutorSpec s;
  if (!node) return s;
  JsonObjectReader r(*node, file, "executor");
  s.workers = static_cast<int>(r.integer("workers", s.workers));
  s.max_attempts = static_cast<int>(r.integer("max_attempts", s.max_attempts));
  r.reject_unknown();
  r.require(s.workers >= 0, "workers", "must be >= 0 (0: one per core)");
  r.require(s.max_attempts >= 1, "max_attempts", "must be at least 1");
  return s;
}

}  // namespace

CampaignConfig parse_campaign_config(const std::string& text, const std::string& file) {
  const json doc = parse_config_json(text, file);
  JsonObjectReader top(doc, file, "");
  CampaignConfig c;
  c.file = file;
  c.name = top.text("name", "");
  top.require(!c.name.empty(), "name", "is required (it names the campaign in the database)");
  if (const json* base = top.object("base")) c.base = *base;
  reject_swept_fields(c.base, file);
  anchor_data_file(c.base, file);
  c.sweep = parse_sweep(top.object("sweep"), file);
  c.duration_tc = top.number("duration_tc", c.duration_tc);
  top.require(c.duration_tc > 0, "duration_tc", "must be positive");
  c.refinement = parse_refinement(top.object("refinement"), file);
  c.executor = parse_executor(top.object("executor"), file);
  top.reject_unknown();
  // Every run the sweep can make must be a valid run config; check one now, naming the base.
  try {
    parse_run_config(run_spec(c, c.sweep.mu_s[0], c.sweep.stress_ratio[0], c.sweep.pressure[0],
                              c.sweep.n[0], 1)
                         .dump(),
                     file);
  } catch (const ConfigError& e) {
    throw ConfigError(file, e.field().empty() ? "base" : "base." + e.field(), e.message());
  }
  return c;
}

CampaignConfig load_campaign_config(const std::string& path) {
  return parse_campaign_config(read_config_file(path), path);
}

json to_json(const CampaignConfig& c) {
  return {{"name", c.name},
          {"base", c.base},
          {"sweep", {{"mu_s", c.sweep.mu_s},
                     {"stress_ratio", c.sweep.stress_ratio},
                     {"pressure", c.sweep.pressure},
                     {"N", c.sweep.n},
                     {"seeds", c.sweep.seeds}}},
          {"duration_tc", c.duration_tc},
          {"refinement", {{"tolerance", c.refinement.tolerance},
                          {"seeds", c.refinement.seeds},
                          {"max_points", c.refinement.max_points}}},
          {"executor", {{"workers", c.executor.workers}, {"max_attempts", c.executor.max_attempts}}}};
}

json run_spec(const CampaignConfig& c, double mu_s, double stress_ratio, double pressure, long n,
              std::uint64_t seed) {
  json spec = c.base;
  spec["N"] = n;
  spec["seed"] = seed;
  spec["duration_tc"] = c.duration_tc;
  spec["contact"]["mu_s"] = mu_s;
  spec["protocol"]["kind"] = "stress";
  spec["protocol"]["pressure"] = pressure;
  spec["protocol"]["stress_ratio"] = stress_ratio;
  return spec;
}

}  // namespace flowarrest
