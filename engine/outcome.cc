#include "engine/outcome.h"

#include <algorithm>
#include <cmath>

#include "engine/internal/binary_io.h"

namespace flowarrest {

std::string to_string(Outcome o) {
  switch (o) {
    case Outcome::kArrest:
      return "arrest";
    case Outcome::kFlow:
      return "flow";
    case Outcome::kFailed:
      return "failed";
    case Outcome::kUndecided:
      break;
  }
  return "undecided";
}

OutcomeDetector::OutcomeDetector(const OutcomeCriteria& criteria, double collision_time,
                                 std::size_t max_history)
    : c_(criteria),
      smoothing_(criteria.smoothing_tc * collision_time),
      confirmation_(criteria.confirmation_tc * collision_time),
      history_(max_history) {}

void OutcomeDetector::add(double time, double inertial_number) {
  if (failed_ || confirmed_) return;
  if (!std::isfinite(inertial_number)) {
    failed_ = true;
    return;
  }
  if (samples_ == 0) first_time_ = time;
  last_time_ = time;
  ++samples_;
  history_.add(time, {inertial_number});
  window_.push_back({time, inertial_number});
  window_sum_ += inertial_number;
  while (window_.front().time < time - smoothing_) {
    window_sum_ -= window_.front().value;
    window_.pop_front();
  }
  smoothed_ = window_sum_ / static_cast<double>(window_.size());
  // Judge only once a full window has been seen.
  const bool full = time - first_time_ >= smoothing_;
  if (full && smoothed_ < c_.arrest_inertial_number) {
    if (arrest_start_ < 0) arrest_start_ = time;
    if (time - arrest_start_ >= confirmation_) confirmed_ = true;
  } else {
    arrest_start_ = -1;
  }
}

void OutcomeDetector::save(engine::internal::BinaryWriter& w) const {
  w.put_vector(std::vector<TimedValue>(window_.begin(), window_.end()));
  w.put(window_sum_);
  w.put(smoothed_);
  w.put(arrest_start_);
  w.put(confirmed_);
  w.put(failed_);
  history_.save(w);
  w.put(samples_);
  w.put(first_time_);
  w.put(last_time_);
}

void OutcomeDetector::restore(engine::internal::BinaryReader& r) {
  const auto window = r.get_vector<TimedValue>();
  window_.assign(window.begin(), window.end());
  window_sum_ = r.get<double>();
  smoothed_ = r.get<double>();
  arrest_start_ = r.get<double>();
  confirmed_ = r.get<bool>();
  failed_ = r.get<bool>();
  history_.restore(r);
  samples_ = r.get<long>();
  first_time_ = r.get<double>();
  last_time_ = r.get<double>();
}

Outcome OutcomeDetector::classify() const {
  if (failed_) return Outcome::kFailed;
  if (confirmed_) return Outcome::kArrest;
  if (samples_ < 8 || smoothed_ <= c_.flow_inertial_number) return Outcome::kUndecided;
  // Steady: the third and the fourth quarter of the run have similar mean I. A record counts
  // in the quarter of its last sample.
  const double t0 = first_time_, t1 = last_time_;
  double third = 0, fourth = 0;
  long n3 = 0, n4 = 0;
  auto count = [&](double t, double sum, long samples) {
    const double f = (t - t0) / (t1 - t0);
    if (f >= 0.5 && f < 0.75) {
      third += sum;
      n3 += samples;
    } else if (f >= 0.75) {
      fourth += sum;
      n4 += samples;
    }
  };
  history_.for_each([&](double t, const auto& sums, long samples) { count(t, sums[0], samples); },
                    /*include_partial=*/true);
  if (n3 == 0 || n4 == 0) return Outcome::kUndecided;
  third /= static_cast<double>(n3);
  fourth /= static_cast<double>(n4);
  const bool steady = std::fabs(third - fourth) < c_.steady_tolerance * 0.5 * (third + fourth);
  const bool above = third > c_.flow_inertial_number && fourth > c_.flow_inertial_number;
  return steady && above ? Outcome::kFlow : Outcome::kUndecided;
}

}  // namespace flowarrest
