#pragma once
// DecimatingSeries: a time series of N values a sample kept in bounded memory. Each record
// holds the sums of `stride` consecutive samples; past max_records, neighbouring records are
// merged in pairs and the stride doubles. Every complete record then holds the same number of
// consecutive samples, so sums and means over windows aligned to records are unchanged; only
// the resolution halves. Shared by the outcome detector and the steady-state recorder.
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "engine/internal/binary_io.h"

namespace flowarrest::engine::internal {

template <std::size_t N>
class DecimatingSeries {
 public:
  using Values = std::array<double, N>;

  // max_records is rounded up to an even number (at least 2), so merging leaves none over.
  explicit DecimatingSeries(std::size_t max_records)
      : max_records_(std::max<std::size_t>(2, max_records + max_records % 2)) {}

  void add(double time, const Values& v) {
    for (std::size_t k = 0; k < N; ++k) pending_[k] += v[k];
    pending_time_ = time;
    if (++pending_count_ < stride_) return;
    records_.push_back({time, pending_});
    pending_.fill(0);
    pending_count_ = 0;
    if (records_.size() >= max_records_) halve();
  }

  // f(time of the record's last sample, sums, samples) for every complete record, then for
  // the partly filled one when include_partial.
  template <class F>
  void for_each(F&& f, bool include_partial) const {
    for (const Record& r : records_) f(r.time, r.sums, stride_);
    if (include_partial && pending_count_ > 0) f(pending_time_, pending_, pending_count_);
  }

  std::size_t size() const { return records_.size(); }
  long stride() const { return stride_; }

  void save(BinaryWriter& w) const {
    w.put(max_records_);
    w.put(stride_);
    w.put_vector(records_);
    w.put(pending_);
    w.put(pending_time_);
    w.put(pending_count_);
  }
  void restore(BinaryReader& r) {
    max_records_ = r.get<std::size_t>();
    stride_ = r.get<long>();
    records_ = r.get_vector<Record>();
    pending_ = r.get<Values>();
    pending_time_ = r.get<double>();
    pending_count_ = r.get<long>();
  }

 private:
  struct Record {
    double time;
    Values sums;
  };

  void halve() {
    const std::size_t pairs = records_.size() / 2;
    for (std::size_t i = 0; i < pairs; ++i) {
      Record merged{records_[2 * i + 1].time, records_[2 * i].sums};
      for (std::size_t k = 0; k < N; ++k) merged.sums[k] += records_[2 * i + 1].sums[k];
      records_[i] = merged;
    }
    records_.resize(pairs);
    stride_ *= 2;
  }

  std::size_t max_records_;
  long stride_ = 1;
  std::vector<Record> records_;
  Values pending_{};
  double pending_time_ = 0;
  long pending_count_ = 0;
};

}  // namespace flowarrest::engine::internal
