#pragma once
// Steady-state means with standard errors by block averaging, over a time window of the
// samples a run recorded (the arrested plateau, or the flowing window after the transient).
#include <array>
#include <string>
#include <vector>

#include "engine/observables.h"
#include "engine/internal/decimating_series.h"

namespace flowarrest {

// The scalar observables a run averages, in output order.
inline constexpr std::array<const char*, 20> kSteadyObservables = {
    "phi", "mu", "p", "tau", "Z", "ac", "gdot", "I",
    "sxx", "syy", "szz", "sxy", "sxz", "syz",
    "Axx", "Ayy", "Azz", "Axy", "Axz", "Ayz"};

struct MeanWithError {
  double mean = 0;
  double error = 0;  // standard error of the mean from block averaging
};

struct SteadyState {
  double t_from = 0, t_to = 0;
  long samples = 0;
  int blocks = 0;
  std::array<MeanWithError, kSteadyObservables.size()> values{};
  const MeanWithError& operator[](const std::string& name) const;
};

// Mean of the block means and their standard error, over `blocks` equal blocks (fewer when
// there are fewer than two samples a block; error 0 with one block).
MeanWithError block_average(const std::vector<double>& series, int blocks);

class SteadyStateRecorder {
 public:
  // Memory stays bounded: past max_records, neighbouring records are averaged in pairs and
  // later samples are grouped in twice as many a record. Every record then holds the same
  // number of consecutive samples, so means over windows aligned to records are unchanged;
  // only the resolution halves.
  explicit SteadyStateRecorder(std::size_t max_records = 1 << 17) : series_(max_records) {}
  void add(const Sample& s);
  SteadyState average(double t_from, double t_to, int blocks = 10) const;
  std::size_t size() const { return series_.size(); }

  void save(engine::internal::BinaryWriter& w) const;
  void restore(engine::internal::BinaryReader& r);

 private:
  engine::internal::DecimatingSeries<kSteadyObservables.size()> series_;
};

}  // namespace flowarrest
