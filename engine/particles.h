#pragma once
// Particles: N spheres in structure-of-arrays storage, so that the force and integration loops
// stream through contiguous doubles.
//
// Units (docs/units.md): mean diameter d = 1, k_n = 1, and a sphere of diameter d has
// mass 1, so m_i = (d_i/d)^3 (material density 6/pi) and the moment of inertia is the solid
// sphere's (2/5) m_i r_i^2.
#include <cstdint>
#include <vector>

namespace flowarrest {

// Solid sphere: I = kInertiaFactor m r^2 (LAMMPS fix nve/sphere's INERTIA).
inline constexpr double kInertiaFactor = 0.4;
// Material density for which a sphere of diameter 1 has mass 1.
inline constexpr double kUnitDensity = 1.909859317102744;  // 6 / pi

struct Particles {
  std::vector<std::int64_t> id;  // 1-based labels kept through I/O (LAMMPS atom-ID)
  std::vector<int> type;
  std::vector<double> radius, mass;
  std::vector<double> x, y, z;     // Cartesian positions (wrapped on neighbour rebuilds)
  std::vector<double> vx, vy, vz;  // peculiar velocities (the affine flow L r is excluded)
  std::vector<double> wx, wy, wz;  // angular velocities
  std::vector<double> fx, fy, fz;  // forces
  std::vector<double> tx, ty, tz;  // torques

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  // Appends a particle at rest with mass from the density and its radius.
  void add(std::int64_t label, int kind, double r, double density, double px, double py,
           double pz);
  void zero_forces();
  // Reorders every column: the particle now at i is the one that was at new_to_old[i].
  void permute(const std::vector<int>& new_to_old);
  // Indices in increasing label order, for output that lists a particle on the same row
  // whatever the engine's current order.
  std::vector<std::size_t> indices_by_id() const;
  std::size_t memory_bytes() const;  // the columns' allocated capacity

  double solid_volume() const;  // sum of pi d_i^3 / 6
  double translational_kinetic_energy() const;
  double rotational_kinetic_energy() const;
};

}  // namespace flowarrest
