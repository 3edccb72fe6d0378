#pragma once
// CampaignConfig: a phase-diagram sweep as a user writes it in JSON (README "Campaigns").
// It names a base run config, the lists to sweep (mu_s, tau_a/p_a, p_a, N) and the seeds per
// state point, the run budget, adaptive refinement and the executor. Parsing is as strict as
// for run configs: errors name the file and the field.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace flowarrest {

struct SweepSpec {
  std::vector<double> mu_s{0.3};
  std::vector<double> stress_ratio{0.0, 0.2, 0.4, 0.6};
  std::vector<double> pressure{1e-4};
  std::vector<long> n{1000};
  int seeds = 3;  // seeds 1..seeds at every state point
};

struct RefinementSpec {
  std::string design = "bisection";  // bisection | likelihood (campaign/refinement.h)
  // bisection: stop once the tau_a/p_a bracket is this narrow; likelihood: once the 95%
  // interval on x_c has this half-width (default 0.01 then).
  double tolerance = 0.02;
  int seeds = 2;            // seeds at each added state point
  int max_points = 6;       // added state points per (mu_s, p_a, N)
};

struct ExecutorSpec {
  int workers = 0;       // 0: one per core
  int max_attempts = 3;  // a run that crashes is retried until it has had this many attempts
};

// A campaign of protocol paths: each run starts from the final state of a run of another
// campaign in the same database (docs/protocol-paths.md). The parent of the run at (mu_s, p_a,
// N, seed) is that campaign's done run at the same mu_s, p_a, N and seed and at tau_a/p_a =
// stress_ratio, if its outcome is `outcome`; a run without one is not planned (until a later
// launch finds it).
struct ParentsSpec {
  std::string campaign;
  double stress_ratio = 0;
  std::string outcome = "any";  // any | arrest | flow | undecided
};

struct CampaignConfig {
  std::string name;
  nlohmann::json base = nlohmann::json::object();  // a run config without the swept fields
  SweepSpec sweep;
  double duration_tc = 3000;  // the run budget t_max, in collision times
  RefinementSpec refinement;
  ExecutorSpec executor;
  std::optional<ParentsSpec> parents;
  std::string file;  // where it was read from, for messages
};

CampaignConfig parse_campaign_config(const std::string& text, const std::string& file);
CampaignConfig load_campaign_config(const std::string& path);
nlohmann::json to_json(const CampaignConfig& c);

// The run config of one run of the campaign: the base with the sweep's values filled in; for
// a run with a parent, started from the parent's output directory instead (its N and seed are
// the parent's).
nlohmann::json run_spec(const CampaignConfig& c, double mu_s, double stress_ratio,
                        double pressure, long n, std::uint64_t seed, const std::string& parent_dir = "");

}  // namespace flowarrest
