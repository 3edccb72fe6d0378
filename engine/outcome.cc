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
      max_history_(std::max<std::size_t>(2, max_history + max_history % 2)) {}

void OutcomeDetector::add(double time, double inertial_number) {
  if (failed_ || confirmed_) return;
  if (!std::isfinite(inertial_number)) {
    failed_ = true;
    return;
  }
  if (samples_ == 0) first_time_ = time;
  last_time_ = time;
  ++samples_;
  pending_sum_ += inertial_number;
  if (++pending_count_ == stride_) {
    history_.push_back({time, pending_sum_});
    pending_sum_ = 0;
    pending_count_ = 0;
    if (history_.size() >= max_history_) halve_history();
  }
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

void OutcomeDetector::halve_history() {
  // history_ holds an even number of records here (max_history_ is even), none left over.
  const std::size_t pairs = history_.size() / 2;
  for (std::size_t i = 0; i < pairs; ++i) {
    history_[i] = {history_[2 * i + 1].time, history_[2 * i].value + history_[2 * i + 1].value};
  }
  history_.resize(pairs);
  stride_ *= 2;
}

void OutcomeDetector::save(internal::BinaryWriter& w) const {
  w.put_vector(std::vector<TimedValue>(window_.begin(), window_.end()));
  w.put(window_sum_);
  w.put(smoothed_);
  w.put(arrest_start_);
  w.put(confirmed_);
  w.put(failed_);
  w.put(max_history_);
  w.put(stride_);
  w.put_vector(history_);
  w.put(pending_sum_);
  w.put(pending_count_);
  w.put(samples_);
  w.put(first_time_);
  w.put(last_time_);
}

void OutcomeDetector::restore(internal::BinaryReader& r) {
  const auto window = r.get_vector<TimedValue>();
  window_.assign(window.begin(), window.end());
  window_sum_ = r.get<double>();
  smoothed_ = r.get<double>();
  arrest_start_ = r.get<double>();
  confirmed_ = r.get<bool>();
  failed_ = r.get<bool>();
  max_history_ = r.get<std::size_t>();
  stride_ = r.get<long>();
  history_ = r.get_vector<TimedValue>();
  pending_sum_ = r.get<double>();
  pending_count_ = r.get<long>();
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
  for (const auto& [t, sum] : history_) count(t, sum, stride_);
  if (pending_count_ > 0) count(last_time_, pending_sum_, pending_count_);
  if (n3 == 0 || n4 == 0) return Outcome::kUndecided;
  third /= static_cast<double>(n3);
  fourth /= static_cast<double>(n4);
  const bool steady = std::fabs(third - fourth) < c_.steady_tolerance * 0.5 * (third + fourth);
  const bool above = third > c_.flow_inertial_number && fourth > c_.flow_inertial_number;
  return steady && above ? Outcome::kFlow : Outcome::kUndecided;
}

}  // namespace flowarrest
