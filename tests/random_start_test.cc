#include "engine/random_start.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/test_support.h"

namespace flowarrest {
namespace {

TEST(RandomStart, NonOverlappingAtTheRequestedVolumeFraction) {
  RandomStartSpec spec;
  spec.n = 600;
  spec.phi = 0.3;
  spec.seed = 4;
  const RandomStart s = make_random_start(spec);
  const Particles& p = s.particles;
  ASSERT_EQ(p.size(), 600u);
  EXPECT_NEAR(p.solid_volume() / s.box.volume(), 0.3, 1e-12);
  EXPECT_EQ(s.box.xy(), 0.0);
  EXPECT_EQ(s.box.lx(), s.box.lz());
  double dmin = 10, dmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    dmin = std::min(dmin, 2 * p.radius[i]);
    dmax = std::max(dmax, 2 * p.radius[i]);
    EXPECT_NEAR(p.mass[i], std::pow(2 * p.radius[i], 3), 1e-14);  // m = d^3 in units of m(d)
    EXPECT_EQ(p.vx[i], 0.0);
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 d = s.box.minimum_image(testing::position(p, i) - testing::position(p, j));
      ASSERT_GE(d.norm(), p.radius[i] + p.radius[j]) << i << " overlaps " << j;
    }
  }
  EXPECT_GE(dmin, 0.9);
  EXPECT_LE(dmax, 1.1);
  EXPECT_LT(dmin, 0.91);  // the whole range is sampled
  EXPECT_GT(dmax, 1.09);
}

TEST(RandomStart, SameSeedSameBitsOtherSeedOtherState) {
  RandomStartSpec spec;
  spec.n = 200;
  const RandomStart a = make_random_start(spec);
  const RandomStart b = make_random_start(spec);
  EXPECT_EQ(a.particles.x, b.particles.x);
  EXPECT_EQ(a.particles.radius, b.particles.radius);
  spec.seed = 2;
  const RandomStart c = make_random_start(spec);
  EXPECT_NE(a.particles.x, c.particles.x);
}

TEST(RandomStart, StandardisedStream) {
  // mt19937_64's 10000th output for the default seed is fixed by the C++ standard
  // (9981545732273789042); our uniform() is its top 53 bits.
  std::mt19937_64 engine(5489u);
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042ull);
  Random rng(5489u);
  for (int i = 0; i < 9999; ++i) rng.uniform();
  EXPECT_EQ(rng.uniform(), static_cast<double>(9981545732273789042ull >> 11) * 0x1.0p-53);
}

TEST(RandomStart, TooDenseIsAClearError) {
  RandomStartSpec spec;
  spec.n = 2000;
  spec.phi = 0.5;
  EXPECT_THROW(make_random_start(spec), PlacementError);
}

}  // namespace
}  // namespace flowarrest
