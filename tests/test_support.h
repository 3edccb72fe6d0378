#pragma once
// Shared helpers for the engine tests.
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "engine/particles.h"
#include "engine/random.h"
#include "engine/random_start.h"
#include "engine/simulation.h"
#include "engine/vec3.h"

namespace flowarrest::testing {

// The index of the particle labelled id (the engine reorders particles at every neighbour
// build; labels stay). Throws when absent.
inline std::size_t index_of(const Particles& p, std::int64_t id) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] == id) return i;
  }
  throw std::out_of_range("no particle labelled " + std::to_string(id));
}

inline Vec3 position(const Particles& p, std::size_t i) { return {p.x[i], p.y[i], p.z[i]}; }
inline Vec3 velocity(const Particles& p, std::size_t i) { return {p.vx[i], p.vy[i], p.vz[i]}; }
inline Vec3 spin(const Particles& p, std::size_t i) { return {p.wx[i], p.wy[i], p.wz[i]}; }
inline Vec3 force(const Particles& p, std::size_t i) { return {p.fx[i], p.fy[i], p.fz[i]}; }
inline Vec3 torque(const Particles& p, std::size_t i) { return {p.tx[i], p.ty[i], p.tz[i]}; }
inline double inertia(const Particles& p, std::size_t i) {
  return kInertiaFactor * p.mass[i] * p.radius[i] * p.radius[i];
}

inline Vec3 linear_momentum(const Particles& p) {
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) m += p.mass[i] * velocity(p, i);
  return m;
}

// Orbital plus spin angular momentum about the origin.
inline Vec3 angular_momentum(const Particles& p) {
  Vec3 l = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    l += p.mass[i] * position(p, i).cross(velocity(p, i)) + inertia(p, i) * spin(p, i);
  }
  return l;
}

// Random velocities and spins with components uniform in [-scale, scale].
inline void randomize_motion(Particles& p, double scale, double spin_scale, std::uint64_t seed) {
  Random rng(seed);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = rng.uniform(-scale, scale);
    p.vy[i] = rng.uniform(-scale, scale);
    p.vz[i] = rng.uniform(-scale, scale);
    p.wx[i] = rng.uniform(-spin_scale, spin_scale);
    p.wy[i] = rng.uniform(-spin_scale, spin_scale);
    p.wz[i] = rng.uniform(-spin_scale, spin_scale);
  }
}

// A fresh, empty scratch directory for one test, private to this process (ctest and several
// checkouts may run tests at once).
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("flowarrest_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string source_path(const std::string& relative) {
  return std::string(FLOWARREST_SOURCE_DIR) + "/" + relative;
}

}  // namespace flowarrest::testing
