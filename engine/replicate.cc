#include "engine/replicate.h"

#include <stdexcept>

namespace flowarrest {

namespace {

TriclinicBox repeated_cell(const TriclinicBox& b, const Copies& n) {
  // H diag(n): the a-vector's length scales with nx, the b-vector (ly, and its tilt xy) with
  // ny, the c-vector (lz, xz and yz) with nz.
  return TriclinicBox(b.lo(), n[0] * b.lx(), n[1] * b.ly(), n[2] * b.lz(), n[1] * b.xy(), n[2] * b.xz(),
                      n[2] * b.yz());
}

void append_copy(const Particles& from, const Vec3& shift, Particles& to) {
  const std::size_t first = to.size();
  to.resize(first + from.size());
  for (std::size_t i = 0; i < from.size(); ++i) {
    const std::size_t k = first + i;
    to.id[k] = static_cast<std::int64_t>(k + 1);
    to.type[k] = from.type[i];
    to.radius[k] = from.radius[i];
    to.mass[k] = from.mass[i];
    to.x[k] = from.x[i] + shift[0];
    to.y[k] = from.y[i] + shift[1];
    to.z[k] = from.z[i] + shift[2];
    to.vx[k] = from.vx[i], to.vy[k] = from.vy[i], to.vz[k] = from.vz[i];
    to.wx[k] = from.wx[i], to.wy[k] = from.wy[i], to.wz[k] = from.wz[i];
  }
}

}  // namespace

SystemState replicate(const SystemState& state, const Copies& copies) {
  for (int n : copies) {
    if (n < 1) throw std::invalid_argument("copies along each lattice vector must be at least 1");
  }
  SystemState out{Particles{}, repeated_cell(state.box, copies)};
  for (int a = 0; a < copies[0]; ++a)
    for (int b = 0; b < copies[1]; ++b)
      for (int c = 0; c < copies[2]; ++c) append_copy(state.particles, state.box.lattice_vector(a, b, c), out.particles);
  out.particles.zero_forces();
  return out;
}

}  // namespace flowarrest
