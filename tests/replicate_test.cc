// replicate(): copies of a periodic state along its lattice vectors, each particle of each copy
// in its original's environment, so with its original's contact forces.
#include "engine/replicate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "engine/simulation.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

using testing::force;
using testing::index_of;
using testing::torque;

SystemState parity_packing() { return read_lammps_data(testing::source_path("tests/lammps/data.parity")); }

TEST(Replicate, ScalesEachLatticeVectorByItsCopies) {
  const SystemState base = parity_packing();
  const SystemState rep = replicate(base, {2, 1, 3});
  const TriclinicBox& b = base.box;
  EXPECT_EQ(rep.particles.size(), 6 * base.particles.size());
  EXPECT_EQ(rep.box.lo(), b.lo());
  EXPECT_EQ(rep.box.lx(), 2 * b.lx());
  EXPECT_EQ(rep.box.ly(), b.ly());
  EXPECT_EQ(rep.box.lz(), 3 * b.lz());
  // The tilts belong to the b- and c-vectors, scaled with their copies.
  EXPECT_EQ(rep.box.xy(), b.xy());
  EXPECT_EQ(rep.box.xz(), 3 * b.xz());
  EXPECT_EQ(rep.box.yz(), 3 * b.yz());
}

TEST(Replicate, CopiesEveryParticleShiftedByALatticeVector) {
  const SystemState base = parity_packing();
  const SystemState rep = replicate(base, {1, 2, 2});
  const Particles& p = base.particles;
  const Particles& q = rep.particles;
  const std::size_t n = p.size();
  std::set<std::int64_t> labels(q.id.begin(), q.id.end());
  EXPECT_EQ(labels.size(), q.size());
  EXPECT_EQ(*labels.begin(), 1);
  // Copy (0, 1, 1) is the fourth block: shifted by the b- and c-vectors.
  const Vec3 shift = base.box.lattice_vector(0, 1, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = 3 * n + i;
    EXPECT_EQ(q.x[k], p.x[i] + shift[0]);
    EXPECT_EQ(q.y[k], p.y[i] + shift[1]);
    EXPECT_EQ(q.z[k], p.z[i] + shift[2]);
    EXPECT_EQ(q.radius[k], p.radius[i]);
    EXPECT_EQ(q.mass[k], p.mass[i]);
    EXPECT_EQ(q.type[k], p.type[i]);
    EXPECT_EQ(testing::velocity(q, k), testing::velocity(p, i));
    EXPECT_EQ(testing::spin(q, k), testing::spin(p, i));
  }
}

// The strongest check that the cell and the shifts agree: a particle near a face of the base
// cell has neighbours through it, which in the copies are real particles of the next copy.
TEST(Replicate, EveryCopyFeelsItsOriginalsForces) {
  const SystemState base = parity_packing();
  const Copies copies{2, 1, 3};
  SystemState rep = replicate(base, copies);
  SimulationParams params;
  params.protocol = RateControlledShear{.shear_rate = 0.02};
  const Simulation original(base.particles, base.box, params);
  const Simulation copied(std::move(rep.particles), rep.box, params);
  const Particles& p = original.particles();
  const Particles& q = copied.particles();
  const std::size_t n = base.particles.size();
  double largest = 0;
  for (std::size_t i = 0; i < p.size(); ++i) largest = std::max(largest, force(p, i).norm());
  ASSERT_GT(largest, 0);
  // Each copy sums its particle's contacts in its own order: equal to a few roundings.
  const double tolerance = 1e-12 * largest;
  for (std::size_t copy = 0; copy < 6; ++copy) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t a = index_of(p, base.particles.id[i]);
      const std::size_t b = index_of(q, static_cast<std::int64_t>(copy * n + i + 1));
      EXPECT_LT((force(q, b) - force(p, a)).norm(), tolerance) << "copy " << copy << ", particle " << i;
      EXPECT_LT((torque(q, b) - torque(p, a)).norm(), tolerance) << "copy " << copy << ", particle " << i;
    }
  }
  EXPECT_EQ(copied.last_tally().contacts, 6 * original.last_tally().contacts);
  EXPECT_LT((copied.last_tally().virial - 6 * original.last_tally().virial).norm(),
            1e-12 * 6 * original.last_tally().virial.norm());
}

TEST(Replicate, RefusesACountBelowOne) {
  const SystemState base = parity_packing();
  EXPECT_THROW(replicate(base, {1, 0, 1}), std::invalid_argument);
  EXPECT_THROW(replicate(base, {-2, 1, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace flowarrest
