// flowarrest_precision_cost: what a campaign's design paid for the precision of mu_c. It replays
// a finished campaign from its database in the order its design chose: first the initial grid,
// then each group of seeds refinement added (in the order recorded with them), refitting the
// outcome and arrest-time models (analysis/boundary_models.h) over the runs done so far after
// each step. It prints, per campaign and boundary, a Markdown row: the runs and particle-steps
// (N times each run's steps, every run counted in full even where campaigns share it) up to
// the first step at which the 95% half-width of the outcome model's mu_c is at most --target,
// and at the end the three estimates of mu_c with their 95% intervals.
//
// Reads the database only. Each campaign's own cost: a run it shares with another campaign in
// the database is counted for both, as each would have paid for it alone.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "analysis/boundary_models.h"
#include "db/store.h"

namespace flowarrest {
namespace {

using Key = std::tuple<double, double, std::int64_t, double, std::int64_t>;  // mu_s, p_a, N, x, seed

Key key_of(const db::RunCoordinates& at) { return {at.mu_s, at.pressure, at.n, at.stress_ratio, at.seed}; }

// N times the steps of each done run of the campaign.
std::map<Key, double> particle_steps(const db::Store& store, std::int64_t id) {
  const db::Store::Table t = store.query(
      "SELECT r.mu_s, r.pressure, r.n, r.stress_ratio, r.seed, res.steps FROM campaign_runs cr"
      " JOIN runs r ON r.id = cr.run_id JOIN results res ON res.run_id = r.id WHERE cr.campaign_id = ?",
      {std::to_string(id)});
  std::map<Key, double> cost;
  for (const auto& row : t.rows) {
    const Key k{std::stod(row[0]), std::stod(row[1]), std::stoll(row[2]), std::stod(row[3]), std::stoll(row[4])};
    cost[k] = std::stod(row[2]) * std::stod(row[5]);
  }
  return cost;
}

// The step at which each run joined the campaign: 0 for the initial grid, k for the seeds of
// the k-th group refinement added (ordinal k - 1).
int step_of(const db::RunCoordinates& at, const std::vector<db::RefinementPoint>& points) {
  for (const db::RefinementPoint& p : points) {
    if (p.at.mu_s == at.mu_s && p.at.pressure == at.pressure && p.at.n == at.n && p.at.stress_ratio == at.stress_ratio &&
        at.seed >= p.at.seed && at.seed < p.at.seed + p.seeds) {
      return p.ordinal + 1;
    }
  }
  return 0;
}

const db::CriticalValueRecord* find(const std::vector<db::CriticalValueRecord>& records, const std::string& method,
                                    const std::string& name) {
  for (const auto& r : records) {
    if (r.method == method && r.name == name) return &r;
  }
  return nullptr;
}

std::optional<double> half_width95(const db::CriticalValueRecord* r) {
  if (!r || !r->value || !r->low95 || !r->high95 || !std::isfinite(*r->low95) || !std::isfinite(*r->high95)) {
    return std::nullopt;
  }
  return (*r->high95 - *r->low95) / 2;
}

std::string shown(const db::CriticalValueRecord* r) {
  if (!r) return "-";
  if (!r->value) return r->bound.empty() ? "none" : r->bound;
  if (r->method == "bracket") return fmt::format("{:.4f} ± {:.4f}", *r->value, r->error);
  if (!r->low95 || !r->high95) return fmt::format("{:.4f}", *r->value);
  return fmt::format("{:.4f} [{:.4f}, {:.4f}]", *r->value, *r->low95, *r->high95);
}

struct Replay {
  int runs = 0;
  double particle_steps = 0;
  std::optional<int> runs_to_target;
  std::optional<double> particle_steps_to_target;
  std::optional<double> final_half_width;
};

Replay replay(const std::vector<db::BoundaryRunRecord>& runs, const std::vector<db::RefinementPoint>& points,
              const std::map<Key, double>& cost, double target) {
  std::vector<int> steps(runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) steps[k] = step_of(runs[k].at, points);
  const int last_step = steps.empty() ? 0 : *std::max_element(steps.begin(), steps.end());
  Replay out;
  std::vector<db::BoundaryRunRecord> so_far;
  for (int step = 0; step <= last_step; ++step) {
    for (std::size_t k = 0; k < runs.size(); ++k) {
      if (steps[k] != step) continue;
      so_far.push_back(runs[k]);
      out.runs += 1;
      const auto c = cost.find(key_of(runs[k].at));
      out.particle_steps += c == cost.end() ? 0 : c->second;
    }
    const auto models = analysis::estimate_with_models(so_far);
    out.final_half_width = half_width95(find(models, "outcome_model", "mu_c"));
    if (!out.runs_to_target && out.final_half_width && *out.final_half_width <= target) {
      out.runs_to_target = out.runs;
      out.particle_steps_to_target = out.particle_steps;
    }
  }
  return out;
}

std::vector<db::BoundaryRunRecord> of_boundary(const std::vector<db::BoundaryRunRecord>& runs, const db::RunCoordinates& b) {
  std::vector<db::BoundaryRunRecord> of;
  for (const auto& r : runs) {
    if (r.at.mu_s == b.mu_s && r.at.pressure == b.pressure && r.at.n == b.n) of.push_back(r);
  }
  return of;
}

}  // namespace
}  // namespace flowarrest

int main(int argc, char** argv) {
  using namespace flowarrest;
  CLI::App app{"flowarrest_precision_cost: the particle-steps a campaign's design spent for a 95% half-width of mu_c"};
  std::string db_path;
  std::vector<std::string> campaigns;
  double target = 0.01;
  app.add_option("--db", db_path, "Results database (opened read-only)")->required();
  app.add_option("--campaign", campaigns, "Campaigns to replay, in table order")->required();
  app.add_option("--target", target, "95% half-width of mu_c (outcome model)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const db::Store store = db::Store::open(db_path, db::Store::Mode::kReadOnly);
    fmt::print("| campaign | boundary | runs | particle-steps | runs to target | particle-steps to target | "
               "final 95% half-width | mu_c bracket | mu_c outcome model (95%) | mu_c arrest time (95%) |\n");
    fmt::print("|---|---|---|---|---|---|---|---|---|---|\n");
    for (const std::string& name : campaigns) {
      const auto id = store.find_campaign(name);
      if (!id) {
        fmt::print(stderr, "error: {}: no campaign named '{}'\n", db_path, name);
        return 2;
      }
      const auto runs = store.done_runs(*id);
      const auto points = store.refinement_points(*id);
      const auto cost = particle_steps(store, *id);
      const auto stored = store.critical_values(*id);
      std::vector<db::RunCoordinates> boundaries;
      for (const auto& r : runs) {
        const bool known = std::any_of(boundaries.begin(), boundaries.end(), [&](const db::RunCoordinates& b) {
          return b.mu_s == r.at.mu_s && b.pressure == r.at.pressure && b.n == r.at.n;
        });
        if (!known) boundaries.push_back(r.at);
      }
      for (const auto& b : boundaries) {
        const Replay rp = replay(of_boundary(runs, b), points, cost, target);
        std::vector<db::CriticalValueRecord> here;
        for (const auto& v : stored) {
          if (v.mu_s == b.mu_s && v.pressure == b.pressure && v.n == b.n) here.push_back(v);
        }
        fmt::print("| {} | mu_s {:g}, p_a {:g}, N {} | {} | {:.3g} | {} | {} | {} | {} | {} | {} |\n", name, b.mu_s,
                   b.pressure, b.n, rp.runs, rp.particle_steps,
                   rp.runs_to_target ? std::to_string(*rp.runs_to_target) : "not reached",
                   rp.particle_steps_to_target ? fmt::format("{:.3g}", *rp.particle_steps_to_target) : "not reached",
                   rp.final_half_width ? fmt::format("{:.4f}", *rp.final_half_width) : "unbounded",
                   shown(find(here, "bracket", "mu_c")), shown(find(here, "outcome_model", "mu_c")),
                   shown(find(here, "arrest_time", "mu_c")));
      }
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  }
  return 0;
}
