#include "engine/cell_dynamics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flowarrest {

Mat3 applied_stress(const StressControlled& s) {
  Mat3 sigma = s.pressure * Mat3::Identity();
  sigma(0, 1) = sigma(1, 0) = -s.shear_stress();
  return sigma;
}

Mat3 project_onto_cell_dof(const Mat3& m, CellDof dof) {
  Mat3 out = m.triangularView<Eigen::Upper>();
  if (dof == CellDof::kVolumeAndShear) {
    const double mean = m.trace() / 3;
    out.diagonal().setConstant(mean);
  }
  return out;
}

Mat3 upper_triangular_exp(const Mat3& a) {
  if (!a.allFinite()) return Mat3::Constant(std::numeric_limits<double>::quiet_NaN());
  // Scale by 2^-squarings, the least power that brings the norm to 1/2 or below, where 14
  // Taylor terms are exact to rounding. With norm = m 2^e, m in [1/2, 1), that is e + 1, or e
  // when m is exactly 1/2. Capped so that 2^squarings stays finite: a norm beyond 2^999 is a
  // diverged cell, whose result overflows anyway.
  const double norm = a.cwiseAbs().rowwise().sum().maxCoeff();
  int exponent = 0;
  const double mantissa = std::frexp(norm, &exponent);
  const int squarings = norm <= 0.5 ? 0 : std::min(mantissa == 0.5 ? exponent : exponent + 1, 1000);
  const Mat3 x = a / std::ldexp(1.0, squarings);
  Mat3 term = Mat3::Identity();
  Mat3 sum = Mat3::Identity();
  for (int k = 1; k <= 14; ++k) {
    term = term * x / k;
    sum += term;
  }
  for (int k = 0; k < squarings; ++k) sum = sum * sum;
  return sum.triangularView<Eigen::Upper>();
}

namespace {

// sum_i weight(i) a_i a_i^T over the particles' vectors a = (ax, ay, az). Six scalar sums: the
// tensor is symmetric, and a 3x3 temporary a particle costs more than the sums themselves.
template <class Weight>
Mat3 weighted_outer_sum(const Particles& p, const std::vector<double>& ax, const std::vector<double>& ay,
                        const std::vector<double>& az, Weight weight) {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double w = weight(i), x = ax[i], y = ay[i], z = az[i];
    xx += w * x * x;
    xy += w * x * y;
    xz += w * x * z;
    yy += w * y * y;
    yz += w * y * z;
    zz += w * z * z;
  }
  Mat3 k;
  k << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return k;
}

}  // namespace

Mat3 kinetic_stress_volume(const Particles& p) {
  return weighted_outer_sum(p, p.vx, p.vy, p.vz, [&](std::size_t i) { return p.mass[i]; });
}

Mat3 rotational_kinetic_tensor(const Particles& p) {
  return weighted_outer_sum(p, p.wx, p.wy, p.wz, [&](std::size_t i) {
    return kInertiaFactor * p.mass[i] * p.radius[i] * p.radius[i];
  });
}

double strain_rate_magnitude(const Mat3& l) {
  const Mat3 d = (l + l.transpose()) / 2;
  return std::sqrt(d.cwiseProduct(d).sum() / 2);
}

}  // namespace flowarrest
