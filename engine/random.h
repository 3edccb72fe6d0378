#pragma once
// Random numbers with a standardised stream: std::mt19937_64's output sequence is fixed by
// the C++ standard, whereas std::*_distribution is not, so the distributions are written here.
// The same seed therefore gives the same numbers on every standard library.
#include <cstdint>
#include <random>

namespace flowarrest {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  // Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace flowarrest
