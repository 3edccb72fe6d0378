#include "analysis/design.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "analysis/outcome_model.h"

namespace flowarrest::analysis {
namespace {

constexpr Design kDesigns[] = {Design::kBisection, Design::kUpAndDown, Design::kNeyer, Design::kLikelihood};

// Uniform in [0, 1) from the generator's bits, the same on every platform.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// `seeds` runs at x, the first `arrests` of them arrested.
void add_point(std::vector<BinaryOutcome>& runs, double x, int arrests, int seeds = 3) {
  for (int i = 0; i < seeds; ++i) runs.push_back({x, i < arrests});
}

// Arrested at 0.0 and 0.2, flowing at 0.4 and 0.6: a bracket from 0.2 to 0.4.
std::vector<BinaryOutcome> separated_grid() {
  std::vector<BinaryOutcome> runs;
  add_point(runs, 0.0, 3);
  add_point(runs, 0.2, 3);
  add_point(runs, 0.4, 0);
  add_point(runs, 0.6, 0);
  return runs;
}

// A target no finite data reach: every design proposes until it has nothing to add.
DesignSettings unreachable_target() {
  DesignSettings settings;
  settings.tolerance = 1e-9;
  return settings;
}

TEST(Design, NamesRoundTripAndUnknownNamesAreRefused) {
  for (Design d : kDesigns) EXPECT_EQ(parse_design(to_string(d)), d);
  EXPECT_EQ(to_string(Design::kUpAndDown), "up-and-down");
  EXPECT_FALSE(parse_design("Bisection").has_value());
  EXPECT_FALSE(parse_design("").has_value());
}

TEST(Bisection, ProposesTheBracketsMidpointAsTheDecimalOfAConfig) {
  const auto x = next_stress_ratio(Design::kBisection, separated_grid(), unreachable_target(), 0);
  ASSERT_TRUE(x.has_value());
  EXPECT_EQ(*x, 0.3);  // exactly: run identities are built from it
}

TEST(Bisection, MixedPointsNeverBecomeSidesAndTheWidestFreePartIsSplitNext) {
  std::vector<BinaryOutcome> runs = separated_grid();
  add_point(runs, 0.3, 2);   // the midpoint, mixed: the bracket stays 0.2 to 0.4
  add_point(runs, 0.25, 2);  // free parts 0.2-0.25, 0.25-0.3, 0.3-0.4
  const auto x = next_stress_ratio(Design::kBisection, runs, unreachable_target(), 2);
  ASSERT_TRUE(x.has_value());
  EXPECT_EQ(*x, 0.35);
}

TEST(Bisection, AnAllArrestedPointInsideNarrowsTheBracket) {
  std::vector<BinaryOutcome> runs = separated_grid();
  add_point(runs, 0.3, 3);
  const auto x = next_stress_ratio(Design::kBisection, runs, unreachable_target(), 1);
  ASSERT_TRUE(x.has_value());
  EXPECT_EQ(*x, 0.35);
}

TEST(Bisection, StopsWhenTheFreePartsAreBelowTheResolution) {
  std::vector<BinaryOutcome> runs;
  add_point(runs, 0.30, 3);
  add_point(runs, 0.31, 2);
  add_point(runs, 0.32, 0);
  DesignSettings settings = unreachable_target();
  settings.resolution = 0.01;
  EXPECT_FALSE(next_stress_ratio(Design::kBisection, runs, settings, 1).has_value());
}

TEST(UpAndDown, StartsAtTheBracketsMidpoint) {
  const auto x = next_stress_ratio(Design::kUpAndDown, separated_grid(), unreachable_target(), 0);
  ASSERT_TRUE(x.has_value());
  EXPECT_EQ(*x, 0.3);
}

TEST(UpAndDown, StepsUpAfterAnArrestMajorityAndDownAfterAFlowMajority) {
  DesignSettings settings = unreachable_target();
  settings.width_guess = 0.02;
  std::vector<BinaryOutcome> arrested = separated_grid();
  add_point(arrested, 0.3, 2);
  EXPECT_EQ(next_stress_ratio(Design::kUpAndDown, arrested, settings, 1), 0.32);
  std::vector<BinaryOutcome> flowed = separated_grid();
  add_point(flowed, 0.3, 1);
  EXPECT_EQ(next_stress_ratio(Design::kUpAndDown, flowed, settings, 1), 0.28);
}

TEST(UpAndDown, ReadsOnlyTheLastStatePointAndRepeatsItOnATie) {
  DesignSettings settings = unreachable_target();
  settings.seeds = 2;
  std::vector<BinaryOutcome> runs = separated_grid();
  add_point(runs, 0.3, 0, 2);  // two flows: the step down to 0.29
  add_point(runs, 0.29, 1, 2);
  EXPECT_EQ(next_stress_ratio(Design::kUpAndDown, runs, settings, 2), 0.29);
}

TEST(UpAndDown, NeverStepsOutOfTheRunsRange) {
  DesignSettings settings = unreachable_target();
  settings.width_guess = 0.5;
  std::vector<BinaryOutcome> runs = separated_grid();
  add_point(runs, 0.3, 3);
  EXPECT_EQ(next_stress_ratio(Design::kUpAndDown, runs, settings, 1), 0.6);
}

TEST(Neyer, BisectsTheGapWhileItIsWiderThanSigmaG) {
  const auto x = next_stress_ratio(Design::kNeyer, separated_grid(), unreachable_target(), 0);
  ASSERT_TRUE(x.has_value());
  EXPECT_EQ(*x, 0.3);
}

TEST(Likelihood, UnderSeparationProposesWithinOrBesideTheGap) {
  const auto x = next_stress_ratio(Design::kLikelihood, separated_grid(), unreachable_target(), 0);
  ASSERT_TRUE(x.has_value());
  EXPECT_GT(*x, 0.0);
  EXPECT_LT(*x, 0.6);
}

// The proposals of the likelihood design before it had a cost model (commit bac75ed), on run
// sets separated and fitted: the default arrest_cost (1) must keep them to the last bit.
TEST(Likelihood, TheDefaultArrestCostKeepsTheCostBlindProposals) {
  EXPECT_EQ(DesignSettings{}.arrest_cost, 1.0);
  std::vector<std::vector<BinaryOutcome>> sets(5, separated_grid());
  add_point(sets[1], 0.3, 3);
  add_point(sets[2], 0.3, 2);
  add_point(sets[2], 0.35, 1);
  add_point(sets[3], 0.3, 3);
  add_point(sets[3], 0.35, 0);
  add_point(sets[3], 0.325, 3);
  sets[4].clear();
  for (double x : {0.0, 0.1, 0.2, 0.3, 0.4, 0.6}) add_point(sets[4], x, x < 0.37 ? 3 : 0);
  add_point(sets[4], 0.35, 2);
  add_point(sets[4], 0.37, 1);
  add_point(sets[4], 0.36, 2);
  const double expected[] = {0.266667, 0.366667, 0.241166, 0.341667, 0.396087};
  DesignSettings explicit_one = unreachable_target();
  explicit_one.arrest_cost = 1.0;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    EXPECT_EQ(next_stress_ratio(Design::kLikelihood, sets[i], DesignSettings{}, 2), expected[i]) << "set " << i;
    EXPECT_EQ(next_stress_ratio(Design::kLikelihood, sets[i], unreachable_target(), 2), expected[i]) << "set " << i;
    EXPECT_EQ(next_stress_ratio(Design::kLikelihood, sets[i], explicit_one, 2), expected[i]) << "set " << i;
  }
}

// Under separation every candidate in the gap is certain to narrow it, and with cheap arrests
// the cost-aware rate prefers the point low in the gap, whose runs most likely arrest.
TEST(Likelihood, CheapArrestsMoveTheProposalTowardTheArrestedSide) {
  DesignSettings cheap = unreachable_target();
  cheap.arrest_cost = 0.3;
  const auto blind = next_stress_ratio(Design::kLikelihood, separated_grid(), unreachable_target(), 0);
  const auto weighed = next_stress_ratio(Design::kLikelihood, separated_grid(), cheap, 0);
  ASSERT_TRUE(blind && weighed);
  EXPECT_LE(*weighed, *blind);
  EXPECT_GT(*weighed, 0.0);
  EXPECT_LT(*weighed, 0.6);
}

TEST(EveryDesign, StopsOnceTheIntervalReachesTheTolerance) {
  std::vector<BinaryOutcome> runs = separated_grid();
  add_point(runs, 0.3, 2);
  add_point(runs, 0.35, 1);
  const ThresholdEstimate e = fit_outcome_model(runs);
  ASSERT_TRUE(e.interval95.bounded());
  DesignSettings reached;
  reached.tolerance = e.interval95.half_width() * 1.001;
  DesignSettings missed;
  missed.tolerance = e.interval95.half_width() * 0.999;
  for (Design d : kDesigns) {
    EXPECT_FALSE(next_stress_ratio(d, runs, reached, 2).has_value()) << to_string(d);
    EXPECT_TRUE(next_stress_ratio(d, runs, missed, 2).has_value()) << to_string(d);
  }
}

TEST(EveryDesign, StopsAfterMaxPoints) {
  std::vector<BinaryOutcome> runs = separated_grid();
  add_point(runs, 0.3, 2);
  DesignSettings settings = unreachable_target();
  settings.max_points = 4;
  for (Design d : kDesigns) {
    EXPECT_TRUE(next_stress_ratio(d, runs, settings, 3).has_value()) << to_string(d);
    EXPECT_FALSE(next_stress_ratio(d, runs, settings, 4).has_value()) << to_string(d);
    EXPECT_FALSE(next_stress_ratio(d, runs, settings, 5).has_value()) << to_string(d);
  }
}

TEST(EveryDesign, AddsNothingWithoutAnArrestBelowAFlow) {
  std::vector<BinaryOutcome> arrested, flowing, one_ratio, inverted;
  add_point(arrested, 0.1, 3);
  add_point(arrested, 0.3, 3);
  add_point(flowing, 0.1, 0);
  add_point(flowing, 0.3, 0);
  add_point(one_ratio, 0.3, 2);
  add_point(inverted, 0.1, 0);
  add_point(inverted, 0.3, 3);
  for (Design d : kDesigns) {
    for (const auto& runs : {arrested, flowing, one_ratio, inverted, std::vector<BinaryOutcome>{}}) {
      EXPECT_FALSE(next_stress_ratio(d, runs, unreachable_target(), 0).has_value()) << to_string(d);
    }
  }
}

TEST(EveryDesign, RefusesInvalidSettingsAndStressRatios) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<DesignSettings> invalid(13, unreachable_target());
  invalid[0].tolerance = 0;
  invalid[1].tolerance = -0.01;
  invalid[2].tolerance = nan;
  invalid[3].seeds = 0;
  invalid[4].resolution = 0;
  invalid[5].resolution = inf;
  invalid[6].width_guess = 0;
  invalid[7].width_guess = nan;
  invalid[8].max_points = 0;
  invalid[9].arrest_cost = 0;
  invalid[10].arrest_cost = -0.3;
  invalid[11].arrest_cost = 1.5;
  invalid[12].arrest_cost = nan;
  std::vector<BinaryOutcome> nan_ratio = separated_grid();
  nan_ratio.push_back({nan, true});
  for (Design d : kDesigns) {
    ASSERT_TRUE(next_stress_ratio(d, separated_grid(), unreachable_target(), 0).has_value()) << to_string(d);
    for (const DesignSettings& settings : invalid) {
      EXPECT_FALSE(next_stress_ratio(d, separated_grid(), settings, 0).has_value()) << to_string(d);
    }
    EXPECT_FALSE(next_stress_ratio(d, nan_ratio, unreachable_target(), 0).has_value()) << to_string(d);
  }
}

// A synthetic boundary: each run at x arrests with probability Phi((x_c - x) / s), or below
// x_c exactly when s = 0.
struct Truth {
  double x_c, s;
};

bool arrests(const Truth& t, double x, std::mt19937_64& rng) {
  const double u = uniform(rng);
  return t.s == 0 ? x < t.x_c : u < normal_cdf((t.x_c - x) / t.s);
}

struct Campaign {
  int runs = 0;
  double cost = 0;  // set by compare(), which knows the accounting's arrest cost
  std::vector<BinaryOutcome> all;
  bool covered = false;
  std::vector<double> proposals;
  double low = 0, high = 0;  // the initial grid's range
};

// The grid of configs/validation.json, three seeds each, then the design's points until it stops.
Campaign run_campaign(Design design, const Truth& truth, std::uint64_t stream, const DesignSettings& settings) {
  std::mt19937_64 rng(stream);
  std::vector<BinaryOutcome> runs;
  for (double x : {0.0, 0.1, 0.2, 0.3, 0.4, 0.6}) {
    for (int seed = 0; seed < 3; ++seed) runs.push_back({x, arrests(truth, x, rng)});
  }
  Campaign c;
  c.low = 0.0, c.high = 0.6;
  int added = 0;
  while (const auto x = next_stress_ratio(design, runs, settings, added)) {
    c.proposals.push_back(*x);
    for (int seed = 0; seed < settings.seeds; ++seed) runs.push_back({*x, arrests(truth, *x, rng)});
    ++added;
  }
  c.runs = static_cast<int>(runs.size());
  c.all = runs;
  c.covered = fit_outcome_model(runs).interval95.contains(truth.x_c);
  return c;
}

TEST(EveryDesign, ProposalsAreOnTheResolutionAndWithinTheRunsRange) {
  DesignSettings settings;
  settings.resolution = 0.001;
  settings.max_points = 8;
  std::mt19937_64 rng(5);
  for (Design d : kDesigns) {
    for (double s : {0.0, 0.02}) {
      const Truth truth{0.3 + 0.15 * uniform(rng), s};
      const Campaign c = run_campaign(d, truth, rng(), settings);
      EXPECT_FALSE(c.proposals.empty()) << to_string(d);
      for (double x : c.proposals) {
        EXPECT_NEAR(x / settings.resolution, std::round(x / settings.resolution), 1e-9) << to_string(d) << " " << x;
        EXPECT_GE(x, c.low) << to_string(d);
        EXPECT_LE(x, c.high) << to_string(d);
      }
    }
  }
}

struct Comparison {
  double mean_runs = 0;
  double mean_cost = 0;  // arrests at the accounting's arrest cost, flows 1
  int covered = 0;
};

// The designs on the same truths and the same stream of outcomes per campaign (the k-th run
// draws the k-th uniform), as bench/design_study.cc does, so that they differ by their choices.
// Each arrest is charged `arrest_cost`, each flow 1, whatever the design's settings say.
Comparison compare(Design design, double s, int campaigns, std::uint64_t seed,
                   const DesignSettings& settings = DesignSettings{}, double arrest_cost = 1.0) {
  std::mt19937_64 rng(seed);
  Comparison result;
  for (int i = 0; i < campaigns; ++i) {
    const Truth truth{0.3 + 0.15 * uniform(rng), s};
    Campaign c = run_campaign(design, truth, rng(), settings);
    for (const BinaryOutcome& r : c.all) c.cost += r.arrested ? arrest_cost : 1.0;
    result.mean_runs += double(c.runs) / campaigns;
    result.mean_cost += c.cost / campaigns;
    result.covered += c.covered;
  }
  return result;
}

// Under a sharp step over 100 campaigns (bench/RESULTS.md) the likelihood design stopped after
// 30.8 runs on average, bisection after 31.9 and up-and-down after 36.3: it places points beside
// a narrow gap, where the penalised profile's interval still widens, before halving the gap
// again. Deterministic: the seed fixes the truths and the outcomes.
TEST(Likelihood, NeedsFewerRunsThanBisectionAndUpAndDownUnderASharpStep) {
  constexpr int kCampaigns = 60;
  constexpr std::uint64_t kSeed = 20261221;
  const Comparison likelihood = compare(Design::kLikelihood, 0, kCampaigns, kSeed);
  const Comparison bisection = compare(Design::kBisection, 0, kCampaigns, kSeed);
  const Comparison up_and_down = compare(Design::kUpAndDown, 0, kCampaigns, kSeed);
  EXPECT_LT(likelihood.mean_runs, bisection.mean_runs);
  EXPECT_LT(likelihood.mean_runs, up_and_down.mean_runs);
  EXPECT_EQ(likelihood.covered, kCampaigns) << "a separated interval holds the bracket";
  std::cout << "mean runs to stop under a sharp step: likelihood " << likelihood.mean_runs << ", bisection "
            << bisection.mean_runs << ", up-and-down " << up_and_down.mean_runs << "\n";
}

// At s = 0.01, where fits rather than gaps decide. Its margin over bisection (38.9 against 42.0
// runs over 100 campaigns) is within the noise of a few dozen, so only up-and-down is checked.
TEST(Likelihood, NeedsFewerRunsThanUpAndDownAndCoversAtItsNominalRate) {
  constexpr int kCampaigns = 40;
  constexpr double kWidth = 0.01;
  constexpr std::uint64_t kSeed = 20261221;
  const Comparison likelihood = compare(Design::kLikelihood, kWidth, kCampaigns, kSeed);
  const Comparison up_and_down = compare(Design::kUpAndDown, kWidth, kCampaigns, kSeed);
  EXPECT_LT(likelihood.mean_runs, up_and_down.mean_runs);
  // 95% over 40 campaigns: a binomial standard error of 3.4%; three of them below is 85%.
  const double coverage = double(likelihood.covered) / kCampaigns;
  EXPECT_GE(coverage, 0.95 - 3 * std::sqrt(0.95 * 0.05 / kCampaigns));
  std::cout << "at s = " << kWidth << ": mean runs to stop, likelihood " << likelihood.mean_runs << ", up-and-down "
            << up_and_down.mean_runs << "; the likelihood design's 95% intervals cover " << coverage << "\n";
}

// Arrests at 0.3 of a flow's cost, about what real runs at N = 2000 pay near x_c
// (bench/RESULTS.md): on the same campaigns the cost-aware design stops at a lower mean cost
// than the same design blind to costs, and its intervals still cover at the nominal rate.
TEST(Likelihood, CheapArrestsLowerTheMeanCostToStopAndCoverageHolds) {
  constexpr int kCampaigns = 40;
  constexpr double kArrestCost = 0.3;
  constexpr std::uint64_t kSeed = 20261221;
  DesignSettings aware;
  aware.arrest_cost = kArrestCost;
  const Comparison weighed = compare(Design::kLikelihood, 0, kCampaigns, kSeed, aware, kArrestCost);
  const Comparison blind = compare(Design::kLikelihood, 0, kCampaigns, kSeed, DesignSettings{}, kArrestCost);
  EXPECT_LT(weighed.mean_cost, blind.mean_cost);
  EXPECT_EQ(weighed.covered, kCampaigns) << "a separated interval holds the bracket";
  std::cout << "arrest cost " << kArrestCost << ", sharp step: mean cost to stop " << weighed.mean_cost
            << " cost-aware against " << blind.mean_cost << " blind (mean runs " << weighed.mean_runs << ", "
            << blind.mean_runs << ")\n";
  // Where the width shows in the data: 95% over 30 campaigns, a binomial standard error of
  // 4.0%; three of them below is 83%.
  constexpr int kWideCampaigns = 30;
  constexpr double kWidth = 0.01;
  const Comparison wide = compare(Design::kLikelihood, kWidth, kWideCampaigns, kSeed, aware, kArrestCost);
  const double coverage = double(wide.covered) / kWideCampaigns;
  EXPECT_GE(coverage, 0.95 - 3 * std::sqrt(0.95 * 0.05 / kWideCampaigns));
  std::cout << "at s = " << kWidth << " the cost-aware design's 95% intervals cover " << coverage << " (mean cost "
            << wide.mean_cost << ")\n";
}

}  // namespace
}  // namespace flowarrest::analysis
