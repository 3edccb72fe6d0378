#include "campaign/campaign_config.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <fmt/format.h>

#include "campaign/refinement.h"
#include "engine/json_object_reader.h"
#include "engine/run_config.h"

namespace flowarrest {

using nlohmann::json;

namespace {

// The base's fields the sweep writes, and what the user writes for each instead.
struct SweptField {
  const char* object;  // "" for a top-level field
  const char* key;
  const char* owner;   // the campaign's field that sets it
};
constexpr SweptField kSweptFields[] = {
    {"", "N", "sweep.N"},
    {"", "seed", "sweep.seeds"},
    {"", "duration_tc", "duration_tc"},
    {"", "steps", "duration_tc"},
    {"contact", "mu_s", "sweep.mu_s"},
    {"protocol", "pressure", "sweep.pressure"},
    {"protocol", "stress_ratio", "sweep.stress_ratio"},
};

std::string dotted(const std::string& object, const std::string& key) {
  return object.empty() ? key : object + "." + key;
}

// The campaign's field a run config's error is about: a swept one is named as the user wrote
// it (sweep.mu_s, not base.contact.mu_s), any other as the base's.
std::string campaign_field(const std::string& run_field) {
  for (const SweptField& f : kSweptFields) {
    if (run_field == dotted(f.object, f.key)) return f.owner;
  }
  return run_field.empty() ? "base" : "base." + run_field;
}

// Fields the sweep owns: a base that sets them would be silently overridden. The objects the
// sweep writes into must be objects, and the protocol, when named, the stress protocol.
void check_base(const json& base, const std::string& file) {
  for (const char* object : {"contact", "protocol"}) {
    if (base.contains(object) && !base[object].is_object()) {
      throw ConfigError(file, std::string("base.") + object, "must be a JSON object");
    }
  }
  for (const SweptField& f : kSweptFields) {
    const bool set = *f.object ? base.contains(f.object) && base[f.object].contains(f.key)
                               : base.contains(f.key);
    if (set) {
      throw ConfigError(file, "base." + dotted(f.object, f.key),
                        std::string("is set by the campaign's ") + f.owner + ", not by the base");
    }
  }
  if (base.contains("protocol") && base["protocol"].contains("kind") &&
      base["protocol"]["kind"] != "stress") {
    throw ConfigError(file, "base.protocol.kind", "must be \"stress\" in a campaign");
  }
}

// Runs execute in their own directories: a relative data-file start must be made absolute,
// relative to the campaign file, as it is for run configs.
void anchor_data_file(json& base, const std::string& file) {
  if (!base.contains("start") || !base["start"].is_object()) return;
  json& start = base["start"];
  if (!start.contains("kind") || start["kind"] != "data_file" || !start.contains("path") ||
      !start["path"].is_string()) {
    return;
  }
  const std::filesystem::path p(start["path"].get<std::string>());
  start["path"] = std::filesystem::absolute(std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

// An integer field read within [low, high] before it is narrowed to int.
int bounded_int(JsonObjectReader& r, const std::string& key, int fallback, long low, long high,
                const std::string& reason) {
  const long v = r.integer(key, fallback);
  r.require(v >= low && v <= high, key, fmt::format("must be in [{}, {}] ({})", low, high, reason));
  return static_cast<int>(v);
}

// Ten times the largest campaign the store's planning and queries are measured at.
constexpr double kMaxPlannedRuns = 1e6;
// The binomial error of an arrest fraction over 10^4 seeds is already below 1%.
constexpr long kMaxSeeds = 10000;

// A negative tau_a/p_a reverses the shear, which only a run that starts from a sheared state
// (a campaign of paths) can do.
SweepSpec parse_sweep(const json* node, const std::string& file, bool reversals_allowed) {
  SweepSpec s;
  if (!node) return s;
  JsonObjectReader r(*node, file, "sweep");
  s.mu_s = r.numbers("mu_s", s.mu_s);
  s.stress_ratio = r.numbers("stress_ratio", s.stress_ratio);
  s.pressure = r.numbers("pressure", s.pressure);
  s.n = r.integers("N", s.n);
  s.seeds = bounded_int(r, "seeds", s.seeds, 1, kMaxSeeds, "more seeds would not sharpen an arrest fraction");
  r.reject_unknown();
  for (double m : s.mu_s) r.require(m >= 0, "mu_s", "must be >= 0");
  for (double x : s.stress_ratio) {
    r.require(x >= 0 || reversals_allowed, "stress_ratio",
              "must be >= 0 (a negative one, a shear reversal, needs parents: a campaign of protocol paths)");
    r.require(x >= -10 && x <= 10, "stress_ratio", "must be within [-10, 10]");
  }
  for (double p : s.pressure) r.require(p > 0, "pressure", "must be positive");
  for (long n : s.n) r.require(n >= 2, "N", "must be at least 2");
  const double runs = static_cast<double>(s.mu_s.size()) * s.stress_ratio.size() * s.pressure.size() *
                      s.n.size() * s.seeds;
  r.require(runs <= kMaxPlannedRuns, "",
            fmt::format("plans {:g} runs (mu_s x stress_ratio x pressure x N x seeds); at most 1e6", runs));
  return s;
}

// The likelihood design's default target: a 95% half-width on x_c of the 0.01 the paper quotes
// on mu_c, which a steady state's internal stress ratio carries over from tau_a/p_a.
constexpr double kLikelihoodTolerance = 0.01;

RefinementSpec parse_refinement(const json* node, const std::string& file) {
  RefinementSpec s;
  if (!node) return s;
  JsonObjectReader r(*node, file, "refinement");
  s.design = r.text("design", s.design);
  const auto design = campaign::parse_refinement_design(s.design);
  r.require(design.has_value(), "design", "must be \"bisection\" or \"likelihood\"");
  if (design == campaign::RefinementDesign::kLikelihood) s.tolerance = kLikelihoodTolerance;
  s.tolerance = r.number("tolerance", s.tolerance);
  s.seeds = bounded_int(r, "seeds", s.seeds, 1, kMaxSeeds, "more seeds would not sharpen an arrest fraction");
  s.max_points = bounded_int(r, "max_points", s.max_points, 0, 1000,
                             "0 disables refinement; each point narrows the bracket, and 1000 "
                             "halvings would pass double precision");
  r.reject_unknown();
  r.require(s.tolerance > 0, "tolerance", "must be positive");
  r.require(s.tolerance <= 10, "tolerance",
            "must be <= 10, the largest tau_a/p_a a run takes: a wider bracket is never refined");
  return s;
}

ExecutorSpec parse_executor(const json* node, const std::string& file) {
  ExecutorSpec s;
  if (!node) return s;
  JsonObjectReader r(*node, file, "executor");
  s.workers = bounded_int(r, "workers", s.workers, 0, 4096,
                          "0: one per core; each worker is a process of its own");
  s.max_attempts = bounded_int(r, "max_attempts", s.max_attempts, 1, 100,
                               "a run that crashed 100 times will crash again");
  r.reject_unknown();
  return s;
}

void check_run(const CampaignConfig& c, double mu_s, double stress_ratio, double pressure, long n) {
  try {
    parse_run_config(run_spec(c, mu_s, stress_ratio, pressure, n, c.sweep.seeds).dump(), c.file);
  } catch (const ConfigError& e) {
    throw ConfigError(c.file, campaign_field(e.field()), e.message());
  }
}

// Every run the sweep can make must be a valid run config, checked now rather than when the
// run is reached. The run config's only bound across two swept fields is on tau_a = ratio *
// p_a, so every other value is checked with the other lists' first.
void check_every_run(const CampaignConfig& c) {
  const SweepSpec& s = c.sweep;
  for (double mu_s : s.mu_s) check_run(c, mu_s, s.stress_ratio[0], s.pressure[0], s.n[0]);
  for (long n : s.n) check_run(c, s.mu_s[0], s.stress_ratio[0], s.pressure[0], n);
  for (double ratio : s.stress_ratio) {
    for (double pressure : s.pressure) check_run(c, s.mu_s[0], ratio, pressure, s.n[0]);
  }
}

std::optional<ParentsSpec> parse_parents(const json* node, const std::string& file) {
  if (!node) return std::nullopt;
  JsonObjectReader r(*node, file, "parents");
  ParentsSpec p;
  p.campaign = r.text("campaign", "");
  r.require(!p.campaign.empty(), "campaign", "is required: the campaign whose runs are the parents");
  r.require(r.has("stress_ratio"), "stress_ratio", "is required: the parents' tau_a/p_a");
  p.stress_ratio = r.number("stress_ratio", 0);
  p.outcome = r.text("outcome", p.outcome);
  r.require(p.outcome == "any" || p.outcome == "arrest" || p.outcome == "flow" || p.outcome == "undecided", "outcome",
            "must be \"any\", \"arrest\", \"flow\" or \"undecided\" (got \"" + p.outcome + "\")");
  r.reject_unknown();
  return p;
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
  check_base(c.base, file);
  anchor_data_file(c.base, file);
  c.parents = parse_parents(top.object("parents"), file);
  c.sweep = parse_sweep(top.object("sweep"), file, c.parents.has_value());
  c.duration_tc = top.number("duration_tc", c.duration_tc);
  top.require(c.duration_tc > 0, "duration_tc", "must be positive");
  c.refinement = parse_refinement(top.object("refinement"), file);
  // The designs and the bracket take flow above the boundary in tau_a/p_a, arrest below.
  const bool reversed = std::any_of(c.sweep.stress_ratio.begin(), c.sweep.stress_ratio.end(), [](double x) { return x < 0; });
  top.require(!reversed || c.refinement.max_points == 0, "refinement.max_points",
              "must be 0 with a negative stress ratio (refinement takes flow above the boundary, arrest below)");
  c.executor = parse_executor(top.object("executor"), file);
  top.require(!c.parents || !c.base.contains("start"), "base.start",
              "must be omitted with parents (each run starts from its parent's final state)");
  // Every run of a campaign of paths has a parent, so its own runs cannot be the first ones:
  // a path of several generations is a chain of campaigns, each the next one's parents.
  top.require(!c.parents || c.parents->campaign != c.name, "parents.campaign",
              "names this campaign itself: its parents must be another campaign's runs (chain campaigns for "
              "several generations)");
  top.reject_unknown();
  check_every_run(c);
  return c;
}

CampaignConfig load_campaign_config(const std::string& path) {
  return parse_campaign_config(read_config_file(path), path);
}

json to_json(const CampaignConfig& c) {
  json j = {{"name", c.name},
          {"base", c.base},
          {"sweep", {{"mu_s", c.sweep.mu_s},
                     {"stress_ratio", c.sweep.stress_ratio},
                     {"pressure", c.sweep.pressure},
                     {"N", c.sweep.n},
                     {"seeds", c.sweep.seeds}}},
          {"duration_tc", c.duration_tc},
          {"refinement", {{"design", c.refinement.design},
                          {"tolerance", c.refinement.tolerance},
                          {"seeds", c.refinement.seeds},
                          {"max_points", c.refinement.max_points}}},
          {"executor", {{"workers", c.executor.workers}, {"max_attempts", c.executor.max_attempts}}}};
  if (c.parents) {
    j["parents"] = {{"campaign", c.parents->campaign},
                    {"stress_ratio", c.parents->stress_ratio},
                    {"outcome", c.parents->outcome}};
  }
  return j;
}

json run_spec(const CampaignConfig& c, double mu_s, double stress_ratio, double pressure, long n,
              std::uint64_t seed, const std::string& parent_dir) {
  json spec = c.base;
  if (parent_dir.empty()) {
    spec["N"] = n;
    spec["seed"] = seed;
  } else {
    spec["start"] = {{"kind", "run"}, {"path", parent_dir}};
  }
  spec["duration_tc"] = c.duration_tc;
  spec["contact"]["mu_s"] = mu_s;
  spec["protocol"]["kind"] = "stress";
  spec["protocol"]["pressure"] = pressure;
  spec["protocol"]["stress_ratio"] = stress_ratio;
  return spec;
}

}  // namespace flowarrest
