#pragma once
// Sequential designs for a flow-arrest boundary: after the initial grid, where to run the next
// state point (one stress ratio x = tau_a/p_a, `seeds` runs) so that the critical ratio x_c of
// the outcome model (analysis/outcome_model.h) is known to a tolerance with as few runs as
// possible. This is a sensitivity test in the sense of engineering statistics: each run is a
// binary response (arrest or flow) to a stimulus x, P(arrest | x) = Phi((x_c - x) / s).
//
// Every design stops by the same rule, so that they can be compared at equal precision: when
// the outcome model's 95% profile interval on x_c has a half-width of at most `tolerance`, when
// `max_points` state points have been added, or when it has nothing useful to add (no bracket
// of an arrest below a flow: no runs, one side only, every run at one stress ratio, no trend).
//
// - kBisection: the campaign's refinement (campaign/refinement.h) with the stopping rule above
//   instead of the bracket's width. State points whose seeds all arrested, or all flowed, are
//   the sides; the bracket runs from the highest all-arrested point below the lowest
//   all-flowing one to that one, and the proposal is its midpoint; when a (mixed) point already
//   sits there, the middle of the widest part of the bracket free of points; nothing when that
//   middle holds a point too (the free parts are below the resolution).
// - kUpAndDown: Dixon & Mood's (1948) up-and-down method in groups of `seeds` runs: one fixed
//   step (`width_guess`; they advise a step near s) up from a state point where most seeds
//   arrested, down from one where most flowed, the same stress ratio again on a tie. It starts
//   at the bracket's midpoint; its last state point is the last run's stress ratio, with the
//   runs there since the previous stress ratio: the runs must be in the order they were added.
// - kNeyer: Neyer's (1994, Technometrics 36:61) D-optimal sensitivity test. While the highest
//   arrest lies more than sigma_g (`width_guess`) below the lowest flow, the gap's midpoint;
//   then, until an arrest lies above a flow, the stress ratio that maximises the determinant of
//   the Fisher information of the probit in (x_c, s) at x_c = the gap's midpoint, s = sigma_g,
//   sigma_g shrinking by 0.8 after each such point; then the same at the current fit (x_c
//   within the data, s at most their span). Its history (which points were which) is replayed
//   from the runs in the order they were added, `seeds` runs a point.
// - kLikelihood: each new state point where its runs most likely bring the 95% interval on x_c
//   to the target. The candidates are the current estimate, the two points of the D-optimal
//   two-point design of the probit, x_c +- 1.138 s, the bracket's midpoint and, while the runs
//   are separated (every arrest below every flow), fractions of the gap and points beside it;
//   for each, every outcome of its `seeds` runs is weighed by its predictive probability under
//   the current fit (a sharp step within the gap while separated) and the 95% profile interval
//   of the runs with it recomputed. An outcome whose half-width reaches the tolerance costs
//   nothing, any other one plus its half-width; the candidate of least expected cost wins: the
//   chance of stopping at the next point first, the narrowest interval among candidates that
//   cannot stop. A one-step look-ahead on the rule the campaign stops by, not on an asymptotic
//   proxy: under separation the penalised profile's interval is not a function of the gap
//   alone (it widens when a narrow gap has few runs beside it), and bisection cannot see that.
//   With `arrest_cost` < 1 (a run that arrests stops early and costs less than one that flows
//   to t_max) the same candidates and outcomes are weighed by what their runs cost: the
//   candidate of the largest expected reduction of that score per expected cost of its
//   `seeds` runs wins, seeds (p_arrest arrest_cost + 1 - p_arrest) with p_arrest the
//   predictive probability that a run arrests (the rate rule of "expected improvement per
//   second", Snoek, Larochelle & Adams 2012); when no candidate is expected to reduce the
//   score, the candidate of least expected score, as with equal costs.
//
// Proposals are rounded to `resolution` (so that run identities built from them are stable) and
// lie within the range of the runs' stress ratios. Up-and-down, Neyer and the likelihood design
// may propose a stress ratio that already holds runs: more seeds there (the caller numbers them
// on from those already run).
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "analysis/outcome_model.h"

namespace flowarrest::analysis {

enum class Design { kBisection, kUpAndDown, kNeyer, kLikelihood };
std::string to_string(Design design);
// "bisection", "up-and-down", "neyer", "likelihood"; nothing for any other name.
std::optional<Design> parse_design(std::string_view name);

struct DesignSettings {
  double tolerance = 0.01;    // stop when the 95% interval's half-width on x_c is at most this
  int seeds = 3;              // runs per new state point: seeds are the unit
  int max_points = 20;        // state points a design may add to a boundary
  double resolution = 1e-6;   // proposals rounded to it
  double width_guess = 0.01;  // s before the data give one: up-and-down's step, Neyer's sigma_g
  // What a run that arrests costs, as a fraction of one that flows to t_max (an arrested run
  // stops at its arrest time); in (0, 1]. 1: every run costs the same, and the likelihood
  // design chooses by its score alone. Only the likelihood design reads it.
  double arrest_cost = 1.0;
};

// The next state point's stress ratio, or nothing when the design stops (target reached, budget
// spent, or nothing useful to add). runs: every done run of the boundary so far, in the order
// they were added (up-and-down and Neyer read their history from it); points_added: the state
// points the design has added so far. Nothing, too, when a setting or a stress ratio is not
// finite or a setting is out of range (tolerance, resolution, width_guess > 0; seeds >= 1;
// 0 < arrest_cost <= 1).
std::optional<double> next_stress_ratio(Design design, std::span<const BinaryOutcome> runs,
                                        const DesignSettings& settings, int points_added);

}  // namespace flowarrest::analysis
