#include "engine/outcome.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "engine/random.h"

namespace flowarrest {
namespace {

// Synthetic inertial-number series, one sample per collision time (tc = 1), with
// multiplicative noise, fed until the detector confirms an arrest or the series ends.
struct Verdict {
  Outcome outcome;
  double arrest_time;
  double stopped_at;
};

Verdict feed(const std::function<double(double)>& inertial_number, double t_max,
             std::size_t max_history = 1 << 14, std::size_t* records = nullptr) {
  OutcomeCriteria c;  // I_arrest 1e-5, I_flow 1e-4, smoothing 50, confirmation 200
  OutcomeDetector d(c, 1.0, max_history);
  Random noise(7);
  double t = 0;
  for (; t <= t_max && !d.arrest_confirmed(); t += 1) {
    d.add(t, inertial_number(t) * (1 + 0.3 * (noise.uniform() - 0.5)));
  }
  if (records) *records = d.history_records();
  return {d.classify(), d.arrest_time(), t};
}

TEST(OutcomeDetector, ArrestIsConfirmedAfterTheWindow) {
  // Flow at I ~ 1e-2 that decays by orders of magnitude from t = 300.
  const Verdict v = feed([](double t) { return t < 300 ? 1e-2 : 1e-2 * std::exp(-(t - 300) / 10); }, 5000);
  EXPECT_EQ(v.outcome, Outcome::kArrest);
  // The window mean is dominated by its largest values: it drops below 1e-5 once the oldest
  // sample in the 50-wide window is near 5e-5, i.e. at t ~ 300 + 10 ln(200) + 50 = 403.
  EXPECT_GT(v.arrest_time, 385);
  EXPECT_LT(v.arrest_time, 420);
  EXPECT_NEAR(v.stopped_at, v.arrest_time + 200, 2) << "stops as soon as arrest is confirmed";
}

TEST(OutcomeDetector, LateArrestAfterALongTransient) {
  const Verdict v = feed([](double t) { return t < 4000 ? 3e-3 : 1e-7; }, 5000);
  EXPECT_EQ(v.outcome, Outcome::kArrest);
  EXPECT_GT(v.arrest_time, 4000);
  EXPECT_LT(v.arrest_time, 4060);
}

TEST(OutcomeDetector, ABriefDipIsNotAnArrest) {
  // Below the threshold for less than the confirmation window, then flowing again.
  const Verdict v = feed([](double t) { return (t > 1000 && t < 1150) ? 1e-8 : 5e-3; }, 4000);
  EXPECT_EQ(v.outcome, Outcome::kFlow);
}

TEST(OutcomeDetector, SteadyFlow) {
  const Verdict v = feed([](double) { return 2e-3; }, 3000);
  EXPECT_EQ(v.outcome, Outcome::kFlow);
  EXPECT_EQ(v.stopped_at, 3001);
}

TEST(OutcomeDetector, CreepBetweenThresholdsIsUndecided) {
  // A slow decay that has not reached the arrest threshold by the end, below the flow floor.
  const Verdict creep = feed([](double t) { return 5e-5 * std::exp(-t / 3000); }, 3000);
  EXPECT_EQ(creep.outcome, Outcome::kUndecided);
  // Still decaying fast above the floor: not steady, so not flow either.
  const Verdict slowing = feed([](double t) { return 1e-2 * std::exp(-t / 500); }, 1200);
  EXPECT_EQ(slowing.outcome, Outcome::kUndecided);
}

TEST(OutcomeDetector, NonFiniteInputFails) {
  const Verdict v = feed([](double t) { return t < 100 ? 1e-3 : std::numeric_limits<double>::quiet_NaN(); }, 1000);
  EXPECT_EQ(v.outcome, Outcome::kFailed);
}

// The steadiness history is bounded: past max_history records it merges neighbours, and the
// verdicts stay those of the full history.
TEST(OutcomeDetector, HistoryStaysBoundedAndKeepsTheVerdict) {
  const std::function<double(double)> series[] = {
      [](double) { return 2e-3; },
      [](double t) { return 1e-2 * std::exp(-t / 20000); },
      [](double t) { return (t > 10000 && t < 10150) ? 1e-8 : 5e-3; },
      [](double t) { return t < 4000 ? 3e-3 : 1e-7; },
      [](double t) { return 5e-3 * (1 + 0.5 * std::sin(t / 300)); },
  };
  for (std::size_t k = 0; k < std::size(series); ++k) {
    std::size_t records = 0;
    const Verdict full = feed(series[k], 40000);
    const Verdict bounded = feed(series[k], 40000, 64, &records);
    EXPECT_EQ(bounded.outcome, full.outcome) << "series " << k;
    EXPECT_EQ(bounded.arrest_time, full.arrest_time) << "series " << k;
    EXPECT_LE(records, 64u) << "series " << k;
  }
  EXPECT_EQ(feed(series[1], 40000, 64).outcome, Outcome::kUndecided);  // still decaying
  EXPECT_EQ(feed(series[0], 40000, 64).outcome, Outcome::kFlow);
}

}  // namespace
}  // namespace flowarrest
