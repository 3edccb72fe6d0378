// flowarrest_design_study: the sequential designs of analysis/design.h compared on synthetic
// boundaries. An oracle draws each run's outcome from the probit P(arrest | x) = Phi((x_c - x)/s)
// (below x_c exactly, for s = 0), x_c uniform in [0.3, 0.45]; every campaign starts from the
// same initial grid (tau_a/p_a 0, 0.1, 0.2, 0.3, 0.4, 0.6, three seeds each, as
// configs/validation.json), then each design adds state points until it stops. Per width s, a
// Markdown table: the runs a campaign had when its design stopped (the grid's 18 included),
// the share that reached the target (the 95% interval's half-width on x_c at most the
// tolerance) within the budget, and the share whose final 95% interval covers the true x_c.
//
// The cost of a campaign (--arrest-cost F): a run that flows costs 1 (it runs to t_max), one
// that arrests F (it stops at its arrest time), the grid's runs included; the tables give the
// mean and median cost to stop beside the runs. F is also the likelihood design's
// DesignSettings::arrest_cost: "likelihood" weighs candidates by it, "likelihood-blind" is the
// same design with arrest_cost 1, scored at F all the same. With F < 1 and no --designs,
// both are compared; at F = 1 (the default) the costs are the runs.
//
// The designs see the same random numbers: the k-th run of a campaign draws the k-th uniform
// of that campaign's stream, whatever its stress ratio, so that they differ by their choices
// alone. Deterministic for a seed, with any number of threads.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "analysis/design.h"
#include "analysis/outcome_model.h"

namespace flowarrest {
namespace {

using analysis::BinaryOutcome;
using analysis::Design;
using analysis::DesignSettings;

// Uniform in [0, 1) from the generator's bits, the same on every platform.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

constexpr double kGrid[] = {0.0, 0.1, 0.2, 0.3, 0.4, 0.6};
constexpr int kGridSeeds = 3;

struct Outcome {
  int runs = 0;
  double cost = 0;  // flows 1, arrests the arrest cost
  bool reached = false, covered = false;
};

// A design as the study names it: the likelihood design with and without its cost model.
struct StudyDesign {
  std::string name;
  Design design;
  bool blind = false;  // arrest_cost 1 in the design, whatever the study charges
};

// One campaign of one design against the truth (x_c, s), its outcomes drawn from `stream`;
// each arrest charged `arrest_cost`, each flow 1.
Outcome run_campaign(Design design, double x_c, double s, std::uint64_t stream, const DesignSettings& settings,
                     double arrest_cost) {
  std::mt19937_64 rng(stream);
  auto draw = [&](double x) {
    const double u = uniform(rng);
    return s == 0 ? x < x_c : u < normal_cdf((x_c - x) / s);
  };
  std::vector<BinaryOutcome> runs;
  for (double x : kGrid) {
    for (int seed = 0; seed < kGridSeeds; ++seed) runs.push_back({x, draw(x)});
  }
  int added = 0;
  while (const auto x = analysis::next_stress_ratio(design, runs, settings, added)) {
    for (int seed = 0; seed < settings.seeds; ++seed) runs.push_back({*x, draw(*x)});
    ++added;
  }
  const analysis::ThresholdEstimate e = analysis::fit_outcome_model(runs);
  Outcome o;
  o.runs = static_cast<int>(runs.size());
  for (const BinaryOutcome& r : runs) o.cost += r.arrested ? arrest_cost : 1.0;
  o.reached = e.has_value() && e.interval95.bounded() && e.interval95.half_width() <= settings.tolerance;
  o.covered = e.has_value() && e.interval95.contains(x_c);
  return o;
}

// The p-th quantile of sorted values, by the nearest rank.
template <typename T>
double quantile(const std::vector<T>& sorted, double p) {
  const std::size_t rank = static_cast<std::size_t>(std::ceil(p * sorted.size()));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

}  // namespace
}  // namespace flowarrest

int main(int argc, char** argv) {
  using namespace flowarrest;
  CLI::App app{"flowarrest_design_study: sequential designs for x_c compared on synthetic boundaries"};
  int campaigns = 400;
  std::uint64_t seed = 20261221;
  DesignSettings settings;
  std::vector<double> widths{0, 0.005, 0.01, 0.02, 0.05};
  std::vector<std::string> design_names{"bisection", "up-and-down", "neyer", "likelihood"};
  int threads = 1;
  double arrest_cost = 1.0;
  app.add_option("--campaigns", campaigns, "campaigns per width (each design runs every one)")->capture_default_str();
  app.add_option("--seed", seed, "seed of the truths and the outcomes")->capture_default_str();
  app.add_option("--tolerance", settings.tolerance, "target: the 95% interval's half-width on x_c")->capture_default_str();
  app.add_option("--max-points", settings.max_points, "state points a design may add")->capture_default_str();
  app.add_option("--seeds", settings.seeds, "runs per added state point")->capture_default_str();
  app.add_option("--width-guess", settings.width_guess, "up-and-down's step and Neyer's sigma_g")->capture_default_str();
  app.add_option("--widths", widths, "transition widths s (0: a sharp step)")->capture_default_str();
  auto* designs_option = app.add_option("--designs", design_names,
                                        "designs to compare (and likelihood-blind: the likelihood design with "
                                        "arrest cost 1; added by default when --arrest-cost < 1)")
                             ->capture_default_str();
  app.add_option("--arrest-cost", arrest_cost,
                 "what an arrested run costs, a flowing one costing 1: the study's accounting and the likelihood "
                 "design's arrest_cost")
      ->capture_default_str();
  app.add_option("--threads", threads, "campaigns run at once")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (!(arrest_cost > 0 && arrest_cost <= 1)) {
    fmt::print(stderr, "--arrest-cost must lie in (0, 1]\n");
    return 2;
  }
  settings.arrest_cost = arrest_cost;
  if (designs_option->count() == 0 && arrest_cost < 1) design_names.push_back("likelihood-blind");
  std::vector<StudyDesign> designs;
  for (const std::string& name : design_names) {
    const bool blind = name == "likelihood-blind";
    const auto d = blind ? std::optional<Design>(Design::kLikelihood) : analysis::parse_design(name);
    if (!d) {
      fmt::print(stderr, "--designs: unknown design '{}'\n", name);
      return 2;
    }
    designs.push_back({name, *d, blind});
  }
  if (campaigns < 1 || threads < 1) {
    fmt::print(stderr, "--campaigns and --threads must be at least 1\n");
    return 2;
  }
  DesignSettings blind_settings = settings;
  blind_settings.arrest_cost = 1.0;

  fmt::print("Designs for x_c: {} campaigns per width, seed {}, target 95% half-width <= {:g}, at most {} points "
             "of {} seeds after a grid of {} runs; up-and-down step / Neyer sigma_g {:g}; an arrest costs {:g} of a flow\n\n",
             campaigns, seed, settings.tolerance, settings.max_points, settings.seeds, std::size(kGrid) * kGridSeeds,
             settings.width_guess, arrest_cost);
  for (std::size_t w = 0; w < widths.size(); ++w) {
    const double s = widths[w];
    // The truths and each campaign's stream of outcomes, drawn in order whatever the threads.
    std::mt19937_64 rng(seed + 1000003 * w);
    std::vector<double> truth(campaigns);
    std::vector<std::uint64_t> stream(campaigns);
    for (int c = 0; c < campaigns; ++c) truth[c] = 0.3 + 0.15 * uniform(rng), stream[c] = rng();
    std::vector<std::vector<Outcome>> outcomes(designs.size(), std::vector<Outcome>(campaigns));
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        for (int c = t; c < campaigns; c += threads) {
          for (std::size_t d = 0; d < designs.size(); ++d) {
            outcomes[d][c] = run_campaign(designs[d].design, truth[c], s, stream[c],
                                          designs[d].blind ? blind_settings : settings, arrest_cost);
          }
        }
      });
    }
    for (std::thread& th : pool) th.join();

    fmt::print("### s = {:g}{}\n\n", s, s == 0 ? " (a sharp step)" : "");
    fmt::print("| design | median runs | mean runs | 90th percentile runs | median cost | mean cost | reached target | "
               "95% interval covers x_c |\n");
    fmt::print("|---|---|---|---|---|---|---|---|\n");
    for (std::size_t d = 0; d < designs.size(); ++d) {
      std::vector<int> runs;
      std::vector<double> costs;
      int reached = 0, covered = 0;
      double sum = 0, cost_sum = 0;
      for (const Outcome& o : outcomes[d]) {
        runs.push_back(o.runs), sum += o.runs, reached += o.reached, covered += o.covered;
        costs.push_back(o.cost), cost_sum += o.cost;
      }
      std::sort(runs.begin(), runs.end());
      std::sort(costs.begin(), costs.end());
      fmt::print("| {} | {:g} | {:.1f} | {:g} | {:.1f} | {:.1f} | {:.1f}% | {:.1f}% |\n", designs[d].name,
                 quantile(runs, 0.5), sum / campaigns, quantile(runs, 0.9), quantile(costs, 0.5), cost_sum / campaigns,
                 100.0 * reached / campaigns, 100.0 * covered / campaigns);
    }
    fmt::print("\n");
    std::fflush(stdout);
  }
  return 0;
}
