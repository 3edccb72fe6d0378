#pragma once
// The online flow/arrest classifier of a stress-controlled run (docs/outcome-detector.md).
//
// It watches the inertial number of the cell's strain rate, I = gdot d sqrt(rho / p_a),
// smoothed by a moving average over smoothing_tc. It does not look at kinetic energy:
// rattlers keep moving after a packing has arrested.
//   arrest:    the smoothed I falls below arrest_inertial_number and stays there for
//              confirmation_tc; t_arrest is when it first fell below.
//   flow:      at the end, the smoothed I is above flow_inertial_number and steady: the mean
//              I over the third and the fourth quarter of the run differ by less than
//              steady_tolerance (relative). The quarters are judged on a bounded history:
//              past max_history records, neighbouring records are merged in pairs and later
//              samples are grouped twice as many a record (each record then holds the same
//              number of samples), so memory and checkpoints stay bounded however long the run.
//   undecided: at the end, neither (for instance a slow creep between the two thresholds).
//   failed:    a non-finite I (the run also fails for other reasons, recorded elsewhere).
#include <deque>
#include <string>
#include <vector>
#include "engine/internal/decimating_series.h"

namespace flowarrest {

struct OutcomeCriteria {
  double arrest_inertial_number = 1e-5;
  double flow_inertial_number = 1e-4;
  double smoothing_tc = 50;      // moving-average window, in collision times
  double confirmation_tc = 200;  // how long arrest must hold, in collision times
  double steady_tolerance = 0.3;
  bool stop_at_arrest = true;  // end the run once arrest is confirmed
};

enum class Outcome { kUndecided, kArrest, kFlow, kFailed };
std::string to_string(Outcome o);

class OutcomeDetector {
 public:
  // times are in simulation units; collision_time converts the criteria's windows.
  // max_history (rounded up to an even number, at least 2) bounds the steadiness history.
  OutcomeDetector(const OutcomeCriteria& criteria, double collision_time,
                  std::size_t max_history = 1 << 14);

  // Feed samples in time order.
  void add(double time, double inertial_number);
  bool arrest_confirmed() const { return confirmed_; }
  bool failed() const { return failed_; }
  double arrest_time() const { return arrest_start_; }  // valid once arrest_confirmed()
  double smoothed() const { return smoothed_; }
  std::size_t history_records() const { return history_.size(); }
  // The verdict once the run has ended (at t_max or at a confirmed arrest).
  Outcome classify() const;

  void save(engine::internal::BinaryWriter& w) const;
  void restore(engine::internal::BinaryReader& r);

 private:
  OutcomeCriteria c_;
  double smoothing_, confirmation_;
  struct TimedValue {
    double time, value;
  };
  std::deque<TimedValue> window_;  // (time, I) within the smoothing window
  double window_sum_ = 0;
  double smoothed_ = 0;
  double arrest_start_ = -1;  // when the smoothed I last went below the threshold
  bool confirmed_ = false;
  bool failed_ = false;
  engine::internal::DecimatingSeries<1> history_;  // I, for the steadiness test
  long samples_ = 0;                       // samples added to the history
  double first_time_ = 0, last_time_ = 0;
};

}  // namespace flowarrest
