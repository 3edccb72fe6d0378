#include "engine/box.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/random.h"

namespace flowarrest {
namespace {

// The shortest of all images n in [-3, 3]^3, found by exhaustion.
Vec3 brute_force_minimum_image(const TriclinicBox& box, const Vec3& d) {
  Vec3 best = d;
  for (int a = -3; a <= 3; ++a)
    for (int b = -3; b <= 3; ++b)
      for (int c = -3; c <= 3; ++c) {
        const Vec3 cand = d - box.lattice_vector(a, b, c);
        if (cand.squaredNorm() < best.squaredNorm()) best = cand;
      }
  return best;
}

TEST(TriclinicBox, MinimumImageIsExactWithinHalfTheThinnestWidth) {
  Random rng(1);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double lx = rng.uniform(5, 10), ly = rng.uniform(5, 10), lz = rng.uniform(5, 10);
    // Every tilt LAMMPS allows between flips, up to (0.5 + margin) of the box length.
    const double t = 0.5 + TriclinicBox::kFlipMargin;
    const TriclinicBox box(Vec3::Zero(), lx, ly, lz, rng.uniform(-t, t) * lx,
                           rng.uniform(-t, t) * lx, rng.uniform(-t, t) * ly);
    const Vec3 d(rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-30, 30));
    const Vec3 truth = brute_force_minimum_image(box, d);
    if (truth.norm() < box.min_width() / 2) {
      EXPECT_NEAR((box.minimum_image(d) - truth).norm(), 0, 1e-12);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(TriclinicBox, WidthsAreFaceSpacings) {
  const TriclinicBox box(Vec3(1, 2, 3), 4, 5, 6, 1.5, -2.0, 0.7);
  const Mat3& h = box.h();
  const Vec3 a = h.col(0), b = h.col(1), c = h.col(2);
  const Vec3 w = box.perpendicular_widths();
  EXPECT_NEAR(w[0], box.volume() / b.cross(c).norm(), 1e-12);
  EXPECT_NEAR(w[1], box.volume() / c.cross(a).norm(), 1e-12);
  EXPECT_NEAR(w[2], box.volume() / a.cross(b).norm(), 1e-12);
  EXPECT_NEAR(box.volume(), a.dot(b.cross(c)), 1e-12);
  EXPECT_NEAR((box.h() * box.h_inverse() - Mat3::Identity()).norm(), 0, 1e-15);
}

TEST(TriclinicBox, ReducedCoordinatesRoundTrip) {
  const TriclinicBox box(Vec3(-1, 0.5, 2), 7, 8, 9, 2.5, -1.0, 3.0);
  const Vec3 r(3.3, -2.2, 7.7);
  EXPECT_NEAR((box.to_cartesian(box.to_reduced(r)) - r).norm(), 0, 1e-14);
  const Vec3 wrapped = r - box.wrap_shift(r);
  const Vec3 s = box.to_reduced(wrapped);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(s[k], 0);
    EXPECT_LT(s[k], 1);
  }
  const Vec3 inside = box.to_cartesian(Vec3(0.2, 0.4, 0.6));
  EXPECT_EQ(box.wrap_shift(inside), Vec3::Zero());
}

// A flip changes the basis, not the lattice: the new cell vectors are integer combinations of
// the old ones and vice versa, and the volume is unchanged.
TEST(TriclinicBox, FlipKeepsTheLattice) {
  const TriclinicBox box(Vec3::Zero(), 10, 10, 10, 6.2, -6.5, 6.05);
  ASSERT_TRUE(box.needs_flip());
  TriclinicBox flipped;
  const FlipCount f = box.flipped(&flipped);
  EXPECT_EQ(f.xy, -1);
  EXPECT_EQ(f.yz, -1);
  EXPECT_FALSE(flipped.needs_flip());
  EXPECT_NEAR(flipped.volume(), box.volume(), 1e-12);
  const Mat3 m = box.h_inverse() * flipped.h();  // integer for the same lattice
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m(i, j), std::round(m(i, j)), 1e-12);
  EXPECT_NEAR(std::fabs(m.determinant()), 1.0, 1e-12);
  // LAMMPS's order: yz -= ly moves xz by -xy, then xz and xy by lx.
  EXPECT_NEAR(flipped.yz(), 6.05 - 10, 1e-12);
  EXPECT_NEAR(flipped.xz(), -6.5 - 6.2 + 10, 1e-12);
  EXPECT_NEAR(flipped.xy(), 6.2 - 10, 1e-12);
}

TEST(TriclinicBox, NoFlipInsideTheMargin) {
  const TriclinicBox box(Vec3::Zero(), 10, 10, 10, 5.99, -5.99, 5.99);
  EXPECT_FALSE(box.needs_flip());
  EXPECT_THROW(TriclinicBox(Vec3::Zero(), 0, 1, 1, 0, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace flowarrest
