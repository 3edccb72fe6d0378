#include "engine/steady_state.h"

#include <cmath>
#include <stdexcept>

#include "engine/internal/binary_io.h"

namespace flowarrest {

const MeanWithError& SteadyState::operator[](const std::string& name) const {
  for (std::size_t k = 0; k < kSteadyObservables.size(); ++k) {
    if (name == kSteadyObservables[k]) return values[k];
  }
  throw std::out_of_range("no steady-state observable named " + name);
}

MeanWithError block_average(const std::vector<double>& series, int blocks) {
  MeanWithError r;
  const long n = static_cast<long>(series.size());
  if (n == 0) return r;
  blocks = static_cast<int>(std::max(1L, std::min<long>(blocks, n / 2)));
  std::vector<double> means(blocks, 0.0);
  for (int b = 0; b < blocks; ++b) {
    const long from = n * b / blocks, to = n * (b + 1) / blocks;
    for (long i = from; i < to; ++i) means[b] += series[i];
    means[b] /= static_cast<double>(to - from);
  }
  for (double m : means) r.mean += m / blocks;
  if (blocks > 1) {
    double var = 0;
    for (double m : means) var += (m - r.mean) * (m - r.mean);
    r.error = std::sqrt(var / (blocks - 1) / blocks);
  }
  return r;
}

void SteadyStateRecorder::add(const Sample& s) {
  const Mat3& t = s.stress;
  const Mat3& a = s.fabric;
  const Record r = {s.phi, s.stress_ratio, s.pressure, s.shear_stress, s.coordination,
                    s.fabric_anisotropy, s.strain_rate, s.inertial_number, t(0, 0), t(1, 1),
                    t(2, 2), t(0, 1), t(0, 2), t(1, 2), a(0, 0), a(1, 1), a(2, 2), a(0, 1),
                    a(0, 2), a(1, 2)};
  for (std::size_t k = 0; k < r.size(); ++k) pending_[k] += r[k];
  if (++pending_count_ < stride_) return;
  for (double& v : pending_) v /= static_cast<double>(stride_);
  records_.push_back(pending_);
  times_.push_back(s.time);
  pending_.fill(0);
  pending_count_ = 0;
  if (records_.size() >= max_records_) halve();
}

void SteadyStateRecorder::halve() {
  const std::size_t pairs = records_.size() / 2;
  for (std::size_t i = 0; i < pairs; ++i) {
    for (std::size_t k = 0; k < kSteadyObservables.size(); ++k) {
      records_[i][k] = 0.5 * (records_[2 * i][k] + records_[2 * i + 1][k]);
    }
    times_[i] = times_[2 * i + 1];
  }
  // An odd record out (only when max_records is odd) is dropped: it would break alignment.
  records_.resize(pairs);
  times_.resize(pairs);
  stride_ *= 2;
}

void SteadyStateRecorder::save(internal::BinaryWriter& w) const {
  w.put(max_records_);
  w.put(stride_);
  w.put_vector(times_);
  w.put_vector(records_);
  w.put(pending_);
  w.put(pending_count_);
}

void SteadyStateRecorder::restore(internal::BinaryReader& r) {
  max_records_ = r.get<std::size_t>();
  stride_ = r.get<long>();
  times_ = r.get_vector<double>();
  records_ = r.get_vector<Record>();
  pending_ = r.get<Record>();
  pending_count_ = r.get<long>();
}

SteadyState SteadyStateRecorder::average(double t_from, double t_to, int blocks) const {
  SteadyState s;
  s.t_from = t_from;
  s.t_to = t_to;
  std::vector<std::vector<double>> columns(kSteadyObservables.size());
  for (std::size_t i = 0; i < records_.size(); ++i) {
    if (times_[i] < t_from || times_[i] > t_to) continue;
    s.samples += stride_;
    for (std::size_t k = 0; k < kSteadyObservables.size(); ++k) columns[k].push_back(records_[i][k]);
  }
  const long n = static_cast<long>(columns[0].size());
  s.blocks = static_cast<int>(std::max(1L, std::min<long>(blocks, n / 2)));
  for (std::size_t k = 0; k < kSteadyObservables.size(); ++k) s.values[k] = block_average(columns[k], blocks);
  return s;
}

}  // namespace flowarrest
