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

Mat3 kinetic_stress_volume(const Particles& p) {
  // Six scalar sums: the tensor is symmetric, and a 3x3 temporary a particle costs more than
  // the sums themselves.
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double m = p.mass[i], vx = p.vx[i], vy = p.vy[i], vz = p.vz[i];
    xx += m * vx * vx;
    xy += m * vx * vy;
    xz += m * vx * vz;
    yy += m * vy * vy;
    yz += m * vy * vz;
    zz += m * vz * vz;
  }
  Mat3 k;
  k << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return k;
}

Mat3 rotational_kinetic_tensor(const Particles& p) {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double inertia = kInertiaFactor * p.mass[i] * p.radius[i] * p.radius[i];
    const double wx = p.wx[i], wy = p.wy[i], wz = p.wz[i];
    xx += inertia * wx * wx;
    xy += inertia * wx * wy;
    xz += inertia * wx * wz;
    yy += inertia * wy * wy;
    yz += inertia * wy * wz;
    zz += inertia * wz * wz;
  }
  Mat3 k;
  k << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return k;
}

double strain_rate_magnitude(const Mat3& l) {
  const Mat3 d = (l + l.transpose()) / 2;
  return std::sqrt(d.cwiseProduct(d).sum() / 2);
}

}  // namespace flowarrest
