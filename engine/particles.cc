#include "engine/particles.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace flowarrest {

void Particles::resize(std::size_t n) {
  id.resize(n);
  type.resize(n, 1);
  for (auto* v : {&radius, &mass, &x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx,
                  &ty, &tz}) {
    v->resize(n, 0.0);
  }
}

void Particles::add(std::int64_t label, int kind, double r, double density, double px, double py,
                    double pz) {
  const std::size_t i = size();
  resize(i + 1);
  id[i] = label;
  type[i] = kind;
  radius[i] = r;
  // LAMMPS's own expression (atom_vec_sphere): mass = 4 pi/3 r^3 density.
  mass[i] = 4.0 * std::numbers::pi / 3.0 * r * r * r * density;
  x[i] = px;
  y[i] = py;
  z[i] = pz;
}

void Particles::zero_forces() {
  for (auto* v : {&fx, &fy, &fz, &tx, &ty, &tz}) {
    std::fill(v->begin(), v->end(), 0.0);
  }
}

double Particles::solid_volume() const {
  double v = 0;
  for (double r : radius) v += 4.0 * std::numbers::pi / 3.0 * r * r * r;
  return v;
}

double Particles::translational_kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    e += mass[i] * (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
  }
  return 0.5 * e;
}

double Particles::rotational_kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    const double inertia = kInertiaFactor * mass[i] * radius[i] * radius[i];
    e += inertia * (wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]);
  }
  return 0.5 * e;
}

namespace {

template <class T>
void permute_column(std::vector<T>& column, const std::vector<int>& new_to_old, std::vector<T>& scratch) {
  scratch.resize(column.size());
  for (std::size_t i = 0; i < column.size(); ++i) scratch[i] = column[static_cast<std::size_t>(new_to_old[i])];
  column.swap(scratch);
}

}  // namespace

std::size_t Particles::memory_bytes() const {
  std::size_t bytes = id.capacity() * sizeof(std::int64_t) + type.capacity() * sizeof(int);
  for (const auto* column : {&radius, &mass, &x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz}) {
    bytes += column->capacity() * sizeof(double);
  }
  return bytes;
}

std::vector<std::size_t> Particles::indices_by_id() const {
  std::vector<std::size_t> rows(size());
  std::iota(rows.begin(), rows.end(), std::size_t{0});
  std::sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  return rows;
}

void Particles::permute(const std::vector<int>& new_to_old) {
  std::vector<std::int64_t> labels;
  permute_column(id, new_to_old, labels);
  std::vector<int> kinds;
  permute_column(type, new_to_old, kinds);
  std::vector<double> scratch;
  for (auto* column : {&radius, &mass, &x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz}) {
    permute_column(*column, new_to_old, scratch);
  }
}

}  // namespace flowarrest
