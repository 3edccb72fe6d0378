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
  series_.add(s.time, {s.phi, s.stress_ratio, s.pressure, s.shear_stress, s.coordination,
                       s.fabric_anisotropy, s.strain_rate, s.inertial_number, t(0, 0), t(1, 1),
                       t(2, 2), t(0, 1), t(0, 2), t(1, 2), a(0, 0), a(1, 1), a(2, 2), a(0, 1),
                       a(0, 2), a(1, 2)});
}

void SteadyStateRecorder::save(engine::internal::BinaryWriter& w) const { series_.save(w); }

void SteadyStateRecorder::restore(engine::internal::BinaryReader& r) { series_.restore(r); }

// Over the complete records whose last sample falls in [t_from, t_to]; each record's mean is
// one entry of the block-averaged series.
SteadyState SteadyStateRecorder::average(double t_from, double t_to, int blocks) const {
  SteadyState s;
  s.t_from = t_from;
  s.t_to = t_to;
  std::vector<std::vector<double>> columns(kSteadyObservables.size());
  series_.for_each(
      [&](double time, const auto& sums, long samples) {
        if (time < t_from || time > t_to) return;
        s.samples += samples;
        for (std::size_t k = 0; k < kSteadyObservables.size(); ++k) {
          columns[k].push_back(sums[k] / static_cast<double>(samples));
        }
      },
      /*include_partial=*/false);
  const long n = static_cast<long>(columns[0].size());
  s.blocks = static_cast<int>(std::max(1L, std::min<long>(blocks, n / 2)));
  for (std::size_t k = 0; k < kSteadyObservables.size(); ++k) s.values[k] = block_average(columns[k], blocks);
  return s;
}

}  // namespace flowarrest
