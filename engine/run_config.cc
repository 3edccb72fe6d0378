#include "engine/run_config.h"
#include "engine/json_object_reader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "engine/final_state.h"
#include "engine/version.h"

namespace flowarrest {

using nlohmann::json;

namespace {

// Error messages are one line: a line break the user typed into a key or a value is shown
// escaped, as JSON would write it.
std::string one_line(const std::string& text) {
  std::string line;
  for (const char c : text) {
    if (c == '\n') {
      line += "\\n";
    } else if (c == '\r') {
      line += "\\r";
    } else {
      line += c;
    }
  }
  return line;
}

}  // namespace

ConfigError::ConfigError(const std::string& file, const std::string& field,
                         const std::string& message)
    : std::runtime_error(
          one_line(file + ": " + (field.empty() ? "" : "field '" + field + "': ") + message)),
      file_(file),
      field_(field),
      message_(message) {}

namespace {

// Beyond 2^53 ~ 9e15 a step count is no longer exact as a double (times, fractions of a run).
constexpr double kMaxSteps = 9e15;

ContactParams parse_contact(const json* node, const std::string& file) {
  ContactParams c;
  if (!node) return c;
  JsonObjectReader r(*node, file, "contact");
  c.k_n = r.number("k_n", c.k_n);
  c.k_t = r.number("k_t", c.k_t);
  c.nu_n = r.number("nu_n", c.nu_n);
  c.nu_t = r.number("nu_t", c.nu_t);
  c.mu_s = r.number("mu_s", c.mu_s);
  c.contact_velocity = r.choice<ContactVelocity>(
      "contact_velocity", "full",
      {{"full", ContactVelocity::kFull}, {"peculiar", ContactVelocity::kPeculiar}});
  r.reject_unknown();
  r.require(c.k_n > 0, "k_n", "must be positive");
  r.require(c.k_n <= 1e6, "k_n", "must be <= 1e6 (k_n = 1 is the unit of stiffness)");
  r.require(c.k_t >= 0, "k_t", "must be >= 0");
  // The time step is scaled on the normal spring alone.
  r.require(c.k_t <= 10 * c.k_n, "k_t",
            fmt::format("must be <= 10 contact.k_n = {:g} (the time step resolves the normal "
                        "spring only)", 10 * c.k_n));
  r.require(c.nu_n >= 0, "nu_n", "must be >= 0");
  r.require(c.nu_t >= 0, "nu_t", "must be >= 0");
  r.require(c.mu_s >= 0, "mu_s", "must be >= 0");
  r.require(c.mu_s <= 100, "mu_s",
            "must be <= 100 (contacts hardly ever slide beyond mu_s ~ 1, the high-friction limit)");
  r.require(2 * c.k_n - c.nu_n * c.nu_n / 4 > 0, "nu_n",
            fmt::format("overdamped contact: the collision time needs 2 contact.k_n > "
                        "contact.nu_n^2/4 (k_n = {:g}, nu_n = {:g})", c.k_n, c.nu_n));
  // A tangential dashpot past the normal one's overdamping bound relaxes faster than any
  // step the collision time allows can follow.
  r.require(c.nu_t * c.nu_t / 4 < 2 * c.k_n, "nu_t",
            fmt::format("overdamped: needs contact.nu_t^2/4 < 2 contact.k_n (nu_t = {:g}, "
                        "k_n = {:g})", c.nu_t, c.k_n));
  return c;
}

StartSpec parse_start(JsonObjectReader& top, const std::string& file) {
  const json* node = top.object("start");
  const bool has_n = top.has("N");
  const bool has_seed = top.has("seed");
  const long n = top.integer("N", 1000);
  const long seed = top.integer("seed", 1);
  std::string kind = "random";
  if (node) {
    JsonObjectReader peek(*node, file, "start");
    kind = peek.text("kind", kind);
  }
  if (kind == "random") {
    RandomStartSpec s;
    s.n = n;
    s.seed = static_cast<std::uint64_t>(seed);
    top.require(n >= 2, "N", "must be at least 2");
    top.require(n <= 100000000, "N", "must be at most 1e8 (particle indices are int)");
    top.require(seed >= 0, "seed", "must be >= 0");
    if (!node) return s;
    JsonObjectReader r(*node, file, "start");
    r.text("kind", "random");
    s.phi = r.number("phi", s.phi);
    s.diameter_min = r.number("diameter_min", s.diameter_min);
    s.diameter_max = r.number("diameter_max", s.diameter_max);
    r.reject_unknown();
    r.require(s.phi > 0 && s.phi <= 0.5, "phi", "must be in (0, 0.5] for a random start");
    // The barostat compresses a cell in proportion to its volume, so the first steps' strain
    // grows as 1/phi: a sparser gas only spends the run collapsing, or diverges at once.
    r.require(s.phi >= 1e-3, "phi", "must be >= 1e-3 (a sparser gas only spends the run collapsing)");
    r.require(s.diameter_min >= 0.01, "diameter_min", "must be >= 0.01 (in units of d)");
    r.require(s.diameter_max >= s.diameter_min, "diameter_max",
              fmt::format("must be >= start.diameter_min = {:g}", s.diameter_min));
    r.require(s.diameter_max <= 100, "diameter_max", "must be <= 100 (in units of d)");
    // The cell list's cells are sized by the largest sphere: a wider spread makes the pair
    // search scan ever more small spheres per cell.
    r.require(s.diameter_max <= 10 * s.diameter_min, "diameter_max",
              fmt::format("must be <= 10 start.diameter_min = {:g}", 10 * s.diameter_min));
    return s;
  }
  JsonObjectReader r(*node, file, "start");
  r.ignore("kind");
  if (kind != "data_file" && kind != "run") {
    r.fail("kind", "must be \"random\", \"data_file\" or \"run\" (got \"" + kind + "\")");
  }
  const std::string what = kind == "run" ? "the parent run sets N" : "the file sets N";
  top.require(!has_n, "N", "must be omitted with start.kind \"" + kind + "\" (" + what + ")");
  top.require(!has_seed, "seed", "must be omitted with start.kind \"" + kind + "\" (nothing is random)");
  const std::string path = r.text("path", "");
  r.require(!path.empty(), "path", "is required with start.kind \"" + kind + "\"");
  // Written into resolved configs; given on input, it must still be the parent's (checked once
  // the rest of the config is read).
  const std::string parent = kind == "run" ? r.text("parent", "") : "";
  r.reject_unknown();
  const std::filesystem::path p(path);
  const auto base = std::filesystem::path(file).parent_path();
  // Absolute, so that the resolved config written next to the results still finds the file.
  const std::string absolute = std::filesystem::absolute(base / p).lexically_normal().string();
  if (kind == "run") return RunStart{absolute, parent};
  return DataFileStart{absolute};
}

// The first of a child's material settings (contact, dt_tc, skin) that differs from its
// parent's, as "field: parent's value, this config's", or nothing.
std::optional<std::string> material_mismatch(const json& parent, const json& child) {
  for (const auto& [key, value] : child["contact"].items()) {
    const json& theirs = parent["contact"][key];
    if (theirs != value) return fmt::format("contact.{}: {} in the parent run, {} here", key, theirs.dump(), value.dump());
  }
  for (const char* key : {"dt_tc", "skin"}) {
    if (parent[key] != child[key]) {
      return fmt::format("{}: {} in the parent run, {} here", key, parent[key].dump(), child[key].dump());
    }
  }
  return std::nullopt;
}

// A run start names a finished run of the same material; its final state's checksum becomes
// the start's parent.
void resolve_run_start(RunConfig& c, const std::string& file) {
  auto* start = std::get_if<RunStart>(&c.start);
  if (start == nullptr) return;
  FinalState parent;
  try {
    parent = read_final_state(start->path);
  } catch (const RunStartError& e) {
    throw ConfigError(file, "start.path", e.what());
  }
  if (!start->parent.empty() && start->parent != parent.checksum) {
    throw ConfigError(file, "start.parent",
                      fmt::format("is {}, but the run in {} now has final state {}: the parent has changed",
                                  start->parent, start->path, parent.checksum));
  }
  const json parent_config = json::parse(parent.parent_config, nullptr, /*allow_exceptions=*/false);
  if (!parent_config.is_object() || !parent_config.contains("contact")) {
    throw ConfigError(file, "start.path", start->path + ": its final state holds no readable config");
  }
  start->parent = parent.checksum;
  if (auto mismatch = material_mismatch(parent_config, to_json(c))) {
    throw ConfigError(file, "start.path",
                      fmt::format("{}: {}: a child run continues its parent's material (contact, dt_tc, skin)",
                                  start->path, *mismatch));
  }
}

// The applied stress read from r's pressure and stress_ratio, `fallback` where they are
// absent, checked against the bounds every stress-controlled run shares.
AppliedStress parse_applied_stress(JsonObjectReader& r, AppliedStress fallback) {
  AppliedStress a;
  a.pressure = r.number("pressure", fallback.pressure);
  a.stress_ratio = r.number("stress_ratio", fallback.stress_ratio);
  r.require(a.pressure > 0, "pressure", "must be positive");
  r.require(a.pressure <= 1, "pressure", "must be <= 1 (in units of k_n/d; a larger pressure squeezes overlaps to the order of the diameter)");
  r.require(a.pressure >= 1e-9, "pressure",
            "must be >= 1e-9 (in units of k_n/d: the overlaps, ~ p_a d, must stay far above "
            "the round-off of the positions)");
  // Negative: the shear reversed (the xy tilt shrinks).
  r.require(std::fabs(a.stress_ratio) <= 10, "stress_ratio",
            "must be within [-10, 10] (a granular packing's macroscopic friction tau/p stays below ~1; "
            "far above it only drives a dilute gas)");
  r.require(std::fabs(a.stress_ratio * a.pressure) <= 1, "stress_ratio",
            fmt::format("gives |tau_a| = |{}stress_ratio * {}pressure| = {:g}, which must be <= 1 k_n/d, as the "
                        "pressure", r.path(""), r.path(""), std::fabs(a.stress_ratio * a.pressure)));
  return a;
}

StressControlled parse_stress_control(JsonObjectReader& r) {
  StressControlled s;
  const AppliedStress applied = parse_applied_stress(r, {s.pressure, s.stress_ratio});
  s.pressure = applied.pressure;
  s.stress_ratio = applied.stress_ratio;
  s.cell_dof = r.choice("cell_dof", kCellDofNames);
  s.drive_stress = r.choice("drive_stress", kDriveStressNames);
  s.cell_mass = r.number("cell_mass", s.cell_mass);
  r.ignore("stages");  // parse_stages reads them, knowing the time step
  r.require(s.cell_mass >= 1e-3, "cell_mass",
            "must be >= 1e-3 (a lighter cell diverges within a few steps)");
  r.require(s.cell_mass <= 1e6, "cell_mass",
            "must be <= 1e6 (a cell that heavy takes ~1e3 times longer than the default's to "
            "respond: longer than any run)");
  return s;
}

Protocol parse_protocol(const json* node, const std::string& file) {
  if (!node) return FixedCell{};
  JsonObjectReader r(*node, file, "protocol");
  const std::string kind = r.text("kind", "nve");
  if (kind != "nve" && kind != "shear_rate" && kind != "stress") {
    r.fail("kind", "must be \"nve\", \"shear_rate\" or \"stress\" (got \"" + kind + "\")");
  }
  r.require(kind == "stress" || !r.has("stages"), "stages", "apply only to the \"stress\" protocol");
  Protocol protocol = FixedCell{};
  if (kind == "shear_rate") {
    RateControlledShear s;
    s.shear_rate = r.number("shear_rate", s.shear_rate);
    r.require(std::fabs(s.shear_rate) <= 1, "shear_rate",
              "must be within [-1, 1] (in sqrt(k_n/m): at 1 neighbours slide past each other "
              "within about one collision time)");
    protocol = s;
  } else if (kind == "stress") {
    protocol = parse_stress_control(r);
  }
  r.reject_unknown();
  return protocol;
}

struct RunLength {
  long steps;
  std::string description;  // where the length comes from, for the messages of what it bounds
};

// A length given as steps or as duration_tc (never both) in steps of dt_tc, `fallback` steps
// when neither is given.
RunLength parse_run_length(JsonObjectReader& r, double dt_tc, long fallback) {
  const bool has_steps = r.has("steps");
  RunLength length{r.integer("steps", fallback), ""};
  length.description = fmt::format("steps = {}", length.steps);
  if (r.has("duration_tc")) {
    r.require(!has_steps, "duration_tc", "give either steps or duration_tc, not both");
    const double duration = r.number("duration_tc", 0);
    r.require(duration >= 0, "duration_tc", "must be >= 0");
    r.require(duration / dt_tc <= kMaxSteps, "duration_tc",
              fmt::format("gives more than 9e15 steps at dt_tc = {:g}", dt_tc));
    length.steps = std::lround(duration / dt_tc);
    length.description =
        fmt::format("duration_tc = {:g} t_c at dt_tc = {:g} gives {} steps", duration, dt_tc, length.steps);
  }
  r.require(length.steps <= kMaxSteps, "steps",
            "must be <= 9e15 (beyond 2^53 a step count loses precision as a time)");
  return length;
}

// protocol.stages of a stress-controlled run: each stage's length, its stress (the previous
// stage's where a field is absent, the protocol's own before the first), whether it ramps
// there, and what else may end it.
std::vector<StressStage> parse_stages(const json* protocol, const std::string& file, const RunConfig& c) {
  const auto* stress = std::get_if<StressControlled>(&c.protocol);
  if (protocol == nullptr || stress == nullptr) return {};
  JsonObjectReader p(*protocol, file, "protocol");
  const json* list = p.array("stages");
  if (list == nullptr) return {};
  AppliedStress previous{stress->pressure, stress->stress_ratio};
  std::vector<StressStage> stages;
  for (std::size_t i = 0; i < list->size(); ++i) {
    JsonObjectReader r((*list)[i], file, fmt::format("protocol.stages[{}]", i));
    StressStage stage;
    r.require(r.has("steps") || r.has("duration_tc"), "duration_tc", "is required (or steps): the stage's length");
    stage.steps = parse_run_length(r, c.dt_tc, 0).steps;
    r.require(stage.steps >= 1, r.has("steps") ? "steps" : "duration_tc", "must give at least one step");
    stage.target = parse_applied_stress(r, previous);
    stage.ramp = r.boolean("ramp", false);
    stage.until = r.choice("until", kStageEndNames);
    r.reject_unknown();
    previous = stage.target;
    stages.push_back(stage);
  }
  return stages;
}

void parse_outcome(const json* node, const std::string& file, RunConfig& c) {
  if (!node) return;
  JsonObjectReader r(*node, file, "outcome");
  OutcomeCriteria& o = c.outcome;
  o.arrest_inertial_number = r.number("arrest_inertial_number", o.arrest_inertial_number);
  o.flow_inertial_number = r.number("flow_inertial_number", o.flow_inertial_number);
  o.smoothing_tc = r.number("smoothing_tc", o.smoothing_tc);
  o.confirmation_tc = r.number("confirmation_tc", o.confirmation_tc);
  o.steady_tolerance = r.number("steady_tolerance", o.steady_tolerance);
  o.stop_at_arrest = r.boolean("stop_at_arrest", o.stop_at_arrest);
  c.flow_window_from = r.number("flow_window_from", c.flow_window_from);
  const long blocks = r.integer("blocks", c.blocks);
  r.require(blocks >= 2, "blocks", "must be at least 2");
  r.require(blocks <= 1000, "blocks", "must be at most 1000");
  c.blocks = static_cast<int>(blocks);
  r.reject_unknown();
  r.require(o.arrest_inertial_number > 0, "arrest_inertial_number", "must be positive");
  // I >~ 1 is a dilute, collisional gas, no longer a dense flow to tell from arrest.
  r.require(o.arrest_inertial_number <= 1, "arrest_inertial_number", "must be <= 1");
  r.require(o.flow_inertial_number <= 1, "flow_inertial_number", "must be <= 1");
  r.require(o.flow_inertial_number >= o.arrest_inertial_number, "flow_inertial_number",
            fmt::format("must be >= outcome.arrest_inertial_number = {:g}", o.arrest_inertial_number));
  // Windows beyond ten times the paper's longest runs (1e6 t_c) are typos, and their length
  // in steps would overflow.
  r.require(o.smoothing_tc > 0, "smoothing_tc", "must be positive");
  r.require(o.smoothing_tc <= 1e7, "smoothing_tc", "must be <= 1e7 t_c");
  r.require(o.confirmation_tc >= 0, "confirmation_tc", "must be >= 0");
  r.require(o.confirmation_tc <= 1e7, "confirmation_tc", "must be <= 1e7 t_c");
  r.require(o.steady_tolerance > 0, "steady_tolerance", "must be positive");
  // The two quarters' means differ by at most twice their mean: 2 accepts every run.
  r.require(o.steady_tolerance <= 2, "steady_tolerance",
            "must be <= 2 (a relative difference of two positive means never exceeds 2)");
  r.require(c.flow_window_from >= 0 && c.flow_window_from < 1, "flow_window_from",
            "must be in [0, 1)");
}

}  // namespace

RunConfig parse_run_config(const std::string& text, const std::string& file) {
  const json doc = parse_config_json(text, file);
  JsonObjectReader top(doc, file, "");
  RunConfig c;
  // Written into resolved configs and informational on input, but still a string: a resume
  // must not take a damaged config.json for its own.
  top.text("engine_version", "");
  c.start = parse_start(top, file);
  c.contact = parse_contact(top.object("contact"), file);
  c.dt_tc = top.number("dt_tc", c.dt_tc);
  top.require(c.dt_tc > 0, "dt_tc", "must be positive");
  top.require(c.dt_tc <= 0.2, "dt_tc", "must be <= 0.2 (a contact needs several steps)");
  top.require(c.dt_tc >= 1e-6, "dt_tc",
              "must be >= 1e-6 (a finer step only adds round-off: the default is 0.02)");
  {
    const double dt = c.dt();
    top.require(std::isfinite(dt) && dt > 0, "dt_tc",
                "gives a time step dt_tc * t_c that is not a positive finite number (check "
                "contact.k_n and contact.nu_n)");
  }
  c.skin = top.number("skin", c.skin);
  c.protocol = parse_protocol(top.object("protocol"), file);
  c.stages = parse_stages(top.object("protocol"), file, c);
  // Where the run's length comes from, for the messages of the fields it bounds.
  std::string run_length;
  if (c.stages.empty()) {
    const RunLength length = parse_run_length(top, c.dt_tc, c.steps);
    c.steps = length.steps;
    run_length = length.description;
  } else {
    for (const char* key : {"steps", "duration_tc"}) {
      top.require(!top.has(key), key, "must be omitted with protocol.stages (each stage gives its own length)");
    }
    c.steps = 0;
    for (const auto& stage : c.stages) {
      c.steps += stage.steps;
      top.require(c.steps <= kMaxSteps, "protocol.stages", "give more than 9e15 steps in all");
    }
    run_length = fmt::format("protocol.stages give {} steps", c.steps);
  }
  top.require(!top.has("outcome") || std::holds_alternative<StressControlled>(c.protocol),
              "outcome", "applies only to the \"stress\" protocol");
  parse_outcome(top.object("outcome"), file, c);
  // By default a short run samples at its end only.
  c.sample_every = top.integer("sample_every", std::min(c.sample_every, std::max(1L, c.steps)));
  c.dump_every = top.integer("dump_every", c.dump_every);
  c.checkpoint_every = top.integer("checkpoint_every", c.checkpoint_every);
  c.checkpoint_every_seconds = top.number("checkpoint_every_seconds", c.checkpoint_every_seconds);
  top.require(c.checkpoint_every >= 0, "checkpoint_every", "must be >= 0 (0 disables)");
  top.require(c.checkpoint_every_seconds >= 0, "checkpoint_every_seconds", "must be >= 0 (0 disables)");
  top.reject_unknown();
  top.require(c.skin > 0, "skin", "must be positive");
  top.require(c.skin <= 1, "skin",
              "must be <= 1 (in d: the list grows as the skin cubed, and past one diameter it "
              "holds the second neighbour shell for nothing)");
  top.require(c.steps >= 0, "steps", "must be >= 0");
  top.require(c.sample_every >= 1, "sample_every", "must be >= 1");
  top.require(c.sample_every <= std::max(1L, c.steps), "sample_every",
              fmt::format("= {} is longer than the run: {}", c.sample_every, run_length));
  if (std::holds_alternative<StressControlled>(c.protocol)) {
    // The detector smooths I over smoothing_tc: it needs several samples in that window.
    top.require(static_cast<double>(c.sample_every) * c.dt_tc <= c.outcome.smoothing_tc / 4,
                "sample_every",
                fmt::format("is too long for the outcome detector: sample_every * dt_tc = {:g} "
                            "t_c must be <= outcome.smoothing_tc / 4 = {:g} t_c",
                            static_cast<double>(c.sample_every) * c.dt_tc,
                            c.outcome.smoothing_tc / 4));
  }
  top.require(c.dump_every >= 0, "dump_every", "must be >= 0 (0 disables dumps)");
  resolve_run_start(c, file);
  return c;
}

RunConfig load_run_config(const std::string& path) {
  return parse_run_config(read_config_file(path), path);
}

json to_json(const RunConfig& c) {
  json j;
  j["engine_version"] = kEngineVersion;
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, RandomStartSpec>) {
          j["N"] = s.n;
          j["seed"] = s.seed;
          j["start"] = {{"kind", "random"},
                        {"phi", s.phi},
                        {"diameter_min", s.diameter_min},
                        {"diameter_max", s.diameter_max}};
        } else if constexpr (std::is_same_v<T, DataFileStart>) {
          j["start"] = {{"kind", "data_file"}, {"path", s.path}};
        } else {
          j["start"] = {{"kind", "run"}, {"path", s.path}, {"parent", s.parent}};
        }
      },
      c.start);
  j["contact"] = {{"k_n", c.contact.k_n},   {"k_t", c.contact.k_t},
                  {"nu_n", c.contact.nu_n}, {"nu_t", c.contact.nu_t},
                  {"mu_s", c.contact.mu_s}, {"contact_velocity", to_string(c.contact.contact_velocity)}};
  j["dt_tc"] = c.dt_tc;
  j["skin"] = c.skin;
  std::visit(
      [&](const auto& p) {
        using T = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<T, FixedCell>) {
          j["protocol"] = {{"kind", "nve"}};
        } else if constexpr (std::is_same_v<T, RateControlledShear>) {
          j["protocol"] = {{"kind", "shear_rate"}, {"shear_rate", p.shear_rate}};
        } else {
          j["protocol"] = {{"kind", "stress"},
                           {"pressure", p.pressure},
                           {"stress_ratio", p.stress_ratio},
                           {"cell_dof", to_string(p.cell_dof)},
                           {"drive_stress", to_string(p.drive_stress)},
                           {"cell_mass", p.cell_mass}};
        }
      },
      c.protocol);
  // A staged run's length is its stages'.
  if (c.stages.empty()) j["steps"] = c.steps;
  for (const auto& stage : c.stages) {
    j["protocol"]["stages"].push_back({{"steps", stage.steps},
                                       {"pressure", stage.target.pressure},
                                       {"stress_ratio", stage.target.stress_ratio},
                                       {"ramp", stage.ramp},
                                       {"until", to_string(stage.until)}});
  }
  j["sample_every"] = c.sample_every;
  j["dump_every"] = c.dump_every;
  j["checkpoint_every"] = c.checkpoint_every;
  j["checkpoint_every_seconds"] = c.checkpoint_every_seconds;
  if (std::holds_alternative<StressControlled>(c.protocol)) {
    const OutcomeCriteria& o = c.outcome;
    j["outcome"] = {{"arrest_inertial_number", o.arrest_inertial_number},
                    {"flow_inertial_number", o.flow_inertial_number},
                    {"smoothing_tc", o.smoothing_tc},
                    {"confirmation_tc", o.confirmation_tc},
                    {"steady_tolerance", o.steady_tolerance},
                    {"stop_at_arrest", o.stop_at_arrest},
                    {"flow_window_from", c.flow_window_from},
                    {"blocks", c.blocks}};
  }
  return j;
}

std::string to_string(ContactVelocity v) {
  return v == ContactVelocity::kFull ? "full" : "peculiar";
}

}  // namespace flowarrest
