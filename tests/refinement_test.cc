#include "campaign/refinement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace flowarrest::campaign {
namespace {

db::StatePoint state_point(double stress_ratio, const std::string& outcome) {
  db::StatePoint point;
  point.at = {.mu_s = 0.3, .stress_ratio = stress_ratio, .pressure = 1e-5, .n = 1000, .seed = 0};
  point.outcome = outcome;
  point.runs = 2;
  point.done = outcome == "pending" ? 0 : 2;
  return point;
}

constexpr double kOracleMuC = 0.3377;
std::string oracle(double stress_ratio) { return stress_ratio < kOracleMuC ? "arrest" : "flow"; }

std::vector<db::StatePoint> initial_grid() {
  std::vector<db::StatePoint> points;
  for (double r : {0.0, 0.2, 0.4, 0.6}) points.push_back(state_point(r, oracle(r)));
  return points;
}

struct Bracket {
  double arrested = -std::numeric_limits<double>::infinity();
  double flowing = std::numeric_limits<double>::infinity();
};

Bracket bracket_of(const std::vector<db::StatePoint>& points) {
  Bracket bracket;
  for (const auto& p : points) {
    if (p.outcome == "flow") bracket.flowing = std::min(bracket.flowing, p.at.stress_ratio);
  }
  for (const auto& p : points) {
    if (p.outcome == "arrest" && p.at.stress_ratio < bracket.flowing) {
      bracket.arrested = std::max(bracket.arrested, p.at.stress_ratio);
    }
  }
  return bracket;
}

// Runs the campaign's loop against the oracle; returns how many points it added.
int refine_until_done(std::vector<db::StatePoint>& points, const RefinementSettings& settings) {
  int added = 0;
  for (int call = 0; call < 100; ++call) {
    const auto proposals = next_stress_ratios(points, settings, added);
    if (proposals.empty()) return added;
    EXPECT_EQ(proposals.size(), 1u);
    points.push_back(state_point(proposals.front(), oracle(proposals.front())));
    ++added;
  }
  ADD_FAILURE() << "refinement did not stop";
  return added;
}

TEST(Refinement, ConvergesOnTheOracleBoundary) {
  const RefinementSettings settings;  // tolerance 0.02, at most 6 points
  auto points = initial_grid();
  const int added = refine_until_done(points, settings);
  const Bracket bracket = bracket_of(points);
  EXPECT_LT(bracket.arrested, kOracleMuC);
  EXPECT_GE(bracket.flowing, kOracleMuC);
  EXPECT_LE(bracket.flowing - bracket.arrested, settings.tolerance);
  EXPECT_GT(added, 0);
  EXPECT_LE(added, settings.max_points);
}

TEST(Refinement, StopsAtThePointBudget) {
  const RefinementSettings settings{.tolerance = 1e-5, .seeds = 2, .max_points = 3};
  auto points = initial_grid();
  EXPECT_EQ(refine_until_done(points, settings), 3);
  const Bracket bracket = bracket_of(points);
  EXPECT_LT(bracket.arrested, kOracleMuC);
  EXPECT_GE(bracket.flowing, kOracleMuC);
  EXPECT_TRUE(next_stress_ratios(points, settings, 3).empty());
}

TEST(Refinement, WaitsWhileAPointIsPending) {
  auto points = initial_grid();
  points.push_back(state_point(0.3, "pending"));
  EXPECT_TRUE(next_stress_ratios(points, {}, 0).empty());
  points.back().outcome = "arrest";
  EXPECT_EQ(next_stress_ratios(points, {}, 1), std::vector<double>{0.35});
}

TEST(Refinement, ProposesTheRoundedMidpoint) {
  const std::vector<db::StatePoint> points{state_point(0.1, "arrest"), state_point(0.2000003, "flow")};
  EXPECT_EQ(next_stress_ratios(points, {}, 0), std::vector<double>{0.15});
}

TEST(Refinement, NeedsBothSides) {
  EXPECT_TRUE(next_stress_ratios({state_point(0.1, "arrest"), state_point(0.3, "arrest")}, {}, 0).empty());
  EXPECT_TRUE(next_stress_ratios({state_point(0.1, "flow"), state_point(0.3, "flow")}, {}, 0).empty());
  EXPECT_TRUE(next_stress_ratios({state_point(0.1, "mixed"), state_point(0.3, "mixed")}, {}, 0).empty());
}

TEST(Refinement, ArrestedPointsAboveTheFirstFlowDoNotWidenTheBracket) {
  const std::vector<db::StatePoint> points{state_point(0.2, "arrest"), state_point(0.3, "flow"),
                                           state_point(0.4, "arrest"), state_point(0.5, "flow")};
  EXPECT_EQ(next_stress_ratios(points, {}, 0), std::vector<double>{0.25});
}

TEST(Refinement, AMixedPointAtTheMidpointSendsTheNextPointBesideIt) {
  std::vector<db::StatePoint> points{state_point(0.2, "arrest"), state_point(0.3, "mixed"),
                                     state_point(0.4, "flow")};
  const auto first = next_stress_ratios(points, {}, 1);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_TRUE(first.front() == 0.25 || first.front() == 0.35) << first.front();

  // With the lower half split further, the wider upper half is next.
  points.push_back(state_point(0.25, "mixed"));
  EXPECT_EQ(next_stress_ratios(points, {}, 2), std::vector<double>{0.35});
}

TEST(Refinement, MixedPointsFillingTheBracketEndRefinement) {
  // The midpoint 0.3175 is taken and both halves are narrower than the tolerance 0.02.
  const std::vector<db::StatePoint> points{state_point(0.30, "arrest"), state_point(0.3175, "mixed"),
                                           state_point(0.335, "flow")};
  EXPECT_TRUE(next_stress_ratios(points, {}, 2).empty());
}

TEST(Refinement, NarrowBracketNeedsNothing) {
  const std::vector<db::StatePoint> points{state_point(0.33, "arrest"), state_point(0.35, "flow")};
  EXPECT_TRUE(next_stress_ratios(points, {}, 0).empty());
}

// The grid 0, 0.1, ..., 0.6 with three seeds each, arresting below a sharp step at 0.37: the
// runs the likelihood design fits, and the state points beside them.
struct Boundary {
  std::vector<db::StatePoint> points;
  std::vector<db::BoundaryRunRecord> runs;
};

Boundary stepped_boundary() {
  Boundary b;
  for (double x : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6}) {
    const std::string outcome = x < 0.37 ? "arrest" : "flow";
    db::StatePoint point = state_point(x, outcome);
    point.runs = point.done = 3;
    b.points.push_back(point);
    for (int seed = 1; seed <= 3; ++seed) {
      db::BoundaryRunRecord run;
      run.at = point.at;
      run.at.seed = seed;
      run.outcome = outcome;
      b.runs.push_back(run);
    }
  }
  return b;
}

TEST(Refinement, TheLikelihoodDesignProposesAPointInTheGapAndSaysWhatItSaw) {
  const Boundary b = stepped_boundary();
  const RefinementSettings settings{.design = RefinementDesign::kLikelihood, .tolerance = 0.01, .seeds = 3, .max_points = 8};
  const auto choice = choose_state_point(b.points, b.runs, settings, 0);
  ASSERT_TRUE(choice);
  EXPECT_GT(choice->stress_ratio, 0.3 - 0.05);
  EXPECT_LT(choice->stress_ratio, 0.4 + 0.05);
  EXPECT_EQ(choice->stress_ratio, std::round(choice->stress_ratio * 1e6) / 1e6) << "rounded to 1e-6";
  EXPECT_NE(choice->reason.find("95% interval on x_c"), std::string::npos) << choice->reason;
  EXPECT_NE(choice->reason.find("over 21 runs"), std::string::npos) << choice->reason;
}

TEST(Refinement, TheLikelihoodDesignWaitsForPendingPointsAndStopsAtItsTargetAndBudget) {
  Boundary b = stepped_boundary();
  RefinementSettings settings{.design = RefinementDesign::kLikelihood, .tolerance = 0.01, .seeds = 3, .max_points = 8};
  EXPECT_FALSE(choose_state_point(b.points, b.runs, settings, 8)) << "budget spent";
  settings.tolerance = 0.2;  // the gap 0.3 .. 0.4 is within it
  EXPECT_FALSE(choose_state_point(b.points, b.runs, settings, 0)) << "target reached";
  settings.tolerance = 0.01;
  b.points.push_back(state_point(0.35, "pending"));
  EXPECT_FALSE(choose_state_point(b.points, b.runs, settings, 1)) << "a point is pending";
}

// Arrests that last 0.3 of a flow's t_max: the design weighs candidates by that cost and says
// so; without durations (all 0 here) every run costs the same and the reason is as before.
TEST(Refinement, TheLikelihoodDesignReadsTheArrestCostFromTheRunsDurations) {
  Boundary b = stepped_boundary();
  const RefinementSettings settings{.design = RefinementDesign::kLikelihood, .tolerance = 0.01, .seeds = 3, .max_points = 8};
  const auto blind = choose_state_point(b.points, b.runs, settings, 0);
  ASSERT_TRUE(blind);
  EXPECT_EQ(blind->reason.find("an arrest costs"), std::string::npos) << blind->reason;
  for (db::BoundaryRunRecord& run : b.runs) run.duration_tc = run.outcome == "arrest" ? 4500.0 : 15000.0;
  b.runs.front().duration_tc = std::numeric_limits<double>::quiet_NaN();  // skipped
  const auto weighed = choose_state_point(b.points, b.runs, settings, 0);
  ASSERT_TRUE(weighed);
  EXPECT_NE(weighed->reason.find("an arrest costs 0.3 of a flow"), std::string::npos) << weighed->reason;
  EXPECT_GT(weighed->stress_ratio, 0.3 - 0.05);
  EXPECT_LT(weighed->stress_ratio, 0.4 + 0.05);
  for (db::BoundaryRunRecord& run : b.runs) run.duration_tc = run.outcome == "arrest" ? 1.0 : 15000.0;
  const auto clamped = choose_state_point(b.points, b.runs, settings, 0);
  ASSERT_TRUE(clamped);
  EXPECT_NE(clamped->reason.find("an arrest costs 0.05 of a flow"), std::string::npos) << clamped->reason;
  // Only the arrests nearest the boundary (at 0.3 here) set the cost: those far below stop sooner.
  for (db::BoundaryRunRecord& run : b.runs) {
    run.duration_tc = run.outcome != "arrest" ? 15000.0 : run.at.stress_ratio == 0.3 ? 4500.0 : 10.0;
  }
  const auto near = choose_state_point(b.points, b.runs, settings, 0);
  ASSERT_TRUE(near);
  EXPECT_NE(near->reason.find("an arrest costs 0.3 of a flow"), std::string::npos) << near->reason;
}

TEST(Refinement, BisectionChoosesWhatNextStressRatiosDoesAndNamesTheBracket) {
  const auto points = initial_grid();
  const RefinementSettings settings;
  const auto choice = choose_state_point(points, {}, settings, 0);
  ASSERT_TRUE(choice);
  EXPECT_EQ(std::vector<double>{choice->stress_ratio}, next_stress_ratios(points, settings, 0));
  EXPECT_EQ(choice->reason, "bracket 0.2 .. 0.4 wider than 0.02");
}

TEST(Refinement, DesignNamesRoundTripAndOthersAreRefused) {
  for (RefinementDesign d : {RefinementDesign::kBisection, RefinementDesign::kLikelihood}) {
    EXPECT_EQ(parse_refinement_design(to_string(d)), d);
  }
  EXPECT_FALSE(parse_refinement_design("Likelihood"));
  EXPECT_FALSE(parse_refinement_design(""));
}

}  // namespace
}  // namespace flowarrest::campaign
