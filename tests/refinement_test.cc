#include "campaign/refinement.h"

#include <gtest/gtest.h>

#include <algorithm>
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

}  // namespace
}  // namespace flowarrest::campaign
