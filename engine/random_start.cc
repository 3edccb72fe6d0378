#include "engine/random_start.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <vector>

#include "engine/random.h"

namespace flowarrest {

namespace {

constexpr int kAttemptsPerSphere = 20000;

// A cubic grid of buckets of side >= the largest diameter, so each overlap check looks at the
// 27 surrounding buckets only. Which spheres are accepted does not depend on the grid, only
// how fast they are checked.
class PlacementGrid {
 public:
  PlacementGrid(double length, double dmax, long spheres)
      : length_(length),
        n_(buckets_per_side(length, dmax, spheres)),
        buckets_(static_cast<std::size_t>(n_) * n_ * n_) {}

  bool overlaps(const Particles& p, double x, double y, double z, double r) const {
    const int bx = bucket(x), by = bucket(y), bz = bucket(z);
    const int reach = n_ == 1 ? 0 : 1;
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          for (int j : buckets_[index(bx + dx, by + dy, bz + dz)]) {
            const double sx = image(x - p.x[j]), sy = image(y - p.y[j]), sz = image(z - p.z[j]);
            const double reach2 = (r + p.radius[j]) * (r + p.radius[j]);
            if (sx * sx + sy * sy + sz * sz < reach2) return true;
          }
        }
    return false;
  }
  void insert(int i, double x, double y, double z) {
    buckets_[index(bucket(x), bucket(y), bucket(z))].push_back(i);
  }

 private:
  // Fewer than three buckets a side would make the 27-bucket stencil visit a bucket twice.
  // In a very dilute cell, larger buckets (about two per sphere) keep the memory in
  // proportion to the spheres rather than to the volume.
  static int buckets_per_side(double length, double dmax, long spheres) {
    const double n = std::min(std::floor(length / dmax), std::ceil(std::cbrt(2.0 * static_cast<double>(spheres))));
    return n < 3 ? 1 : static_cast<int>(n);
  }
  int bucket(double c) const { return std::min(n_ - 1, static_cast<int>(c / length_ * n_)); }
  std::size_t index(int a, int b, int c) const {
    auto wrap = [this](int k) { return static_cast<std::size_t>((k % n_ + n_) % n_); };
    const auto n = static_cast<std::size_t>(n_);
    return wrap(a) + n * (wrap(b) + n * wrap(c));
  }
  double image(double d) const { return d - length_ * std::nearbyint(d / length_); }

  double length_;
  int n_;
  std::vector<std::vector<int>> buckets_;
};

}  // namespace

RandomStart make_random_start(const RandomStartSpec& spec) {
  Random rng(spec.seed);
  std::vector<double> diameters(spec.n);
  double solid = 0;
  for (auto& d : diameters) {
    d = rng.uniform(spec.diameter_min, spec.diameter_max);
    solid += std::numbers::pi / 6 * d * d * d;
  }
  const double length = std::cbrt(solid / spec.phi);
  RandomStart start{Particles{}, TriclinicBox::cubic(length)};
  Particles& p = start.particles;
  PlacementGrid grid(length, spec.diameter_max, spec.n);
  for (long i = 0; i < spec.n; ++i) {
    const double r = diameters[i] / 2;
    bool placed = false;
    for (int attempt = 0; attempt < kAttemptsPerSphere && !placed; ++attempt) {
      const double x = rng.uniform() * length, y = rng.uniform() * length,
                   z = rng.uniform() * length;
      if (grid.overlaps(p, x, y, z, r)) continue;
      p.add(i + 1, 1, r, kUnitDensity, x, y, z);
      grid.insert(static_cast<int>(i), x, y, z);
      placed = true;
    }
    if (!placed) {
      throw PlacementError(fmt::format(
          "could not place sphere {} of {} without overlap after {} attempts: phi = {} is too "
          "dense for random placement (random sequential addition stalls near 0.38; use 0.3 "
          "or less)",
          i + 1, spec.n, kAttemptsPerSphere, spec.phi));
    }
  }
  return start;
}

}  // namespace flowarrest
