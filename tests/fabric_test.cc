// The contact fabric A^c = 15/2 (<n n> - 1/3) on lattices whose contact directions are known.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/observables.h"
#include "engine/simulation.h"

namespace flowarrest {
namespace {

// Unit spheres on a rectangular lattice; only the neighbours closer than d touch.
Sample lattice_sample(int n, double ax, double ay, double az) {
  Particles p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        p.add(static_cast<long>(p.size()) + 1, 1, 0.5, kUnitDensity, (i + 0.5) * ax, (j + 0.5) * ay, (k + 0.5) * az);
      }
  Simulation sim(std::move(p), TriclinicBox(Vec3::Zero(), n * ax, n * ay, n * az, 0, 0, 0), SimulationParams{});
  return take_sample(sim);
}

TEST(Fabric, IsotropicContactsHaveNoAnisotropy) {
  const Sample s = lattice_sample(4, 0.99, 0.99, 0.99);  // simple cubic: contacts along x, y, z
  EXPECT_EQ(s.contacts, 3 * 64);
  EXPECT_DOUBLE_EQ(s.coordination, 6.0);
  EXPECT_NEAR(s.fabric_anisotropy, 0, 1e-12);
  EXPECT_NEAR(s.fabric.norm(), 0, 1e-12);
}

TEST(Fabric, ChainsAlongXGiveTheAnalyticTensor) {
  const Sample s = lattice_sample(4, 0.99, 1.5, 1.5);  // contacts along x only
  EXPECT_EQ(s.contacts, 64);
  EXPECT_DOUBLE_EQ(s.coordination, 2.0);
  // <n n> = e_x e_x: A = 15/2 diag(2/3, -1/3, -1/3), a^c = sqrt(A : A / 2) = sqrt(75/4).
  EXPECT_NEAR(s.fabric(0, 0), 5.0, 1e-12);
  EXPECT_NEAR(s.fabric(1, 1), -2.5, 1e-12);
  EXPECT_NEAR(s.fabric(2, 2), -2.5, 1e-12);
  EXPECT_NEAR(s.fabric(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(s.fabric_anisotropy, std::sqrt(75.0 / 4), 1e-12);
}

TEST(Fabric, ContactStressOfTheCubicLattice) {
  // Each contact carries f = k_n delta along its axis; sigma_xx = (1/V) sum f r = per-axis
  // contacts x f x r / V, the same on all three axes; no shear.
  const Sample s = lattice_sample(4, 0.99, 0.99, 0.99);
  const double expected = 64 * 0.01 * 0.99 / std::pow(4 * 0.99, 3);
  EXPECT_NEAR(s.stress(0, 0), expected, 1e-15);
  EXPECT_NEAR(s.stress(2, 2), expected, 1e-15);
  EXPECT_NEAR(s.stress(0, 1), 0, 1e-18);
  EXPECT_NEAR(s.stress_ratio, 0, 1e-10);
}

}  // namespace
}  // namespace flowarrest
