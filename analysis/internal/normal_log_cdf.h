#pragma once
// log Phi(z), the logarithm of the standard normal distribution function, accurate in both
// tails: a likelihood far from its maximum holds runs whose probability underflows a double.
#include <cmath>
#include <numbers>

namespace flowarrest::analysis::internal {

inline double normal_log_cdf(double z) {
  // erfc underflows below z ~ -37; there the asymptotic series of Mills' ratio holds to
  // round-off (Abramowitz & Stegun 26.2.12).
  if (z > -30) return std::log(0.5 * std::erfc(-z / std::numbers::sqrt2));
  const double z2 = z * z;
  const double series = 1 - 1 / z2 + 3 / (z2 * z2) - 15 / (z2 * z2 * z2);
  return -0.5 * z2 - std::log(-z) - 0.5 * std::log(2 * std::numbers::pi) + std::log(series);
}

}  // namespace flowarrest::analysis::internal
