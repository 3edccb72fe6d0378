// Two-body contacts checked against the analytic spring-dashpot solution and the Coulomb law.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/contact_law.h"
#include "engine/simulation.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

using testing::force;
using testing::position;
using testing::torque;
using testing::velocity;

// Two unit spheres (d = 1, m = 1) in a large cell, sphere 0 at x0 moving with v0.
Simulation two_spheres(const Vec3& x0, const Vec3& v0, const Vec3& x1, const Vec3& v1,
                       const ContactParams& contact, double dt) {
  Particles p;
  p.add(1, 1, 0.5, kUnitDensity, x0[0], x0[1], x0[2]);
  p.add(2, 1, 0.5, kUnitDensity, x1[0], x1[1], x1[2]);
  p.vx = {v0[0], v1[0]};
  p.vy = {v0[1], v1[1]};
  p.vz = {v0[2], v1[2]};
  SimulationParams params;
  params.contact = contact;
  params.dt = dt;
  return Simulation(std::move(p), TriclinicBox::cubic(20), params);
}

struct CollisionRecord {
  double duration = 0;
  double restitution = 0;
};

CollisionRecord head_on(const ContactParams& contact, double dt) {
  const double v0 = 0.01;
  Simulation sim = two_spheres({9.0, 10, 10}, {v0, 0, 0}, {10.5, 10, 10}, {-v0, 0, 0}, contact, dt);
  long touching_steps = 0;
  bool touched = false;
  for (long s = 0; s < 10000000; ++s) {
    sim.step(true);
    const bool overlap = sim.last_tally().overlaps > 0;
    touched |= overlap;
    touching_steps += overlap;
    if (touched && !overlap) break;
  }
  const Particles& p = sim.particles();
  return {touching_steps * dt, (p.vx[1] - p.vx[0]) / (2 * v0)};
}

TEST(HeadOnCollision, RestitutionAndDurationMatchTheDampedOscillator) {
  ContactParams contact;
  contact.mu_s = 0.3;
  const double tc = collision_time(contact);  // pi / sqrt(2 k_n/m - nu_n^2/4), m_eff = m/2
  const double e_exact = std::exp(-contact.nu_n * tc / 2);
  for (double dt : {tc / 500, tc / 2000}) {
    const CollisionRecord r = head_on(contact, dt);
    // Contact is seen at whole steps: the duration is known to within a step at each end.
    EXPECT_NEAR(r.duration, tc, 2 * dt) << "dt = " << dt;
    // The dashpot switches on with a jump of m_eff nu_n v at first touch and off at the last,
    // which velocity-Verlet resolves only to O(nu_n dt) in relative velocity at each end.
    EXPECT_NEAR(r.restitution, e_exact, 2 * contact.nu_n * dt * e_exact) << "dt = " << dt;
  }
  EXPECT_NEAR(e_exact, 0.5688, 1e-4);  // docs/units.md, section 2: e_n = 0.569 for the defaults
}

TEST(HeadOnCollision, ElasticWithoutDamping) {
  ContactParams contact;
  contact.nu_n = 0;
  const double tc = collision_time(contact);
  const CollisionRecord r = head_on(contact, tc / 1000);
  EXPECT_NEAR(r.restitution, 1.0, 1e-5);
  EXPECT_NEAR(r.duration, tc, 2 * tc / 1000);
}

// A held contact (fixed overlap) with a steady tangential sliding velocity: the tangential
// spring loads linearly and then slides at exactly mu_s |F_n|.
TEST(CoulombCap, SlidingStartsAtMuTimesNormalForce) {
  ContactParams p;
  p.nu_t = 0;  // a pure spring, so the loading is linear in time
  p.mu_s = 0.3;
  const double dt = 0.01, vslide = 0.002, overlap = 0.01;
  const HookeHistoryEvaluator eval(p, dt, true);
  ContactInput c{};
  c.delx = 1.0 - overlap;  // i at +x of j, along the line of centres
  c.rsq = c.delx * c.delx;
  c.radi = c.radj = 0.5;
  c.meff = 0.5;
  c.vr2 = vslide;  // i slides along +y relative to j
  double shear[3] = {0, 0, 0};
  ContactOutput out{};
  const double fn = p.k_n * overlap;
  const double cap = p.mu_s * fn;
  const long steps_to_cap = static_cast<long>(std::ceil(cap / (p.k_t * vslide * dt)));
  for (long k = 1; k <= 2 * steps_to_cap; ++k) {
    eval(c, shear, out);
    EXPECT_NEAR(out.fx, fn, 1e-15);
    EXPECT_DOUBLE_EQ(out.fz, 0.0);
    const double elastic = p.k_t * vslide * dt * static_cast<double>(k);
    if (elastic <= cap) {
      EXPECT_NEAR(out.fy, -elastic, 1e-15) << "step " << k;  // opposes the sliding
    } else {
      EXPECT_NEAR(out.fy, -cap, 1e-15) << "step " << k;
      // The stored spring is shortened to the cap, so unloading starts from the cap.
      EXPECT_NEAR(shear[1], cap / p.k_t, 1e-14);
    }
  }
}

TEST(CoulombCap, DampingCountsTowardsTheCap) {
  ContactParams p;
  p.mu_s = 0.1;
  const HookeHistoryEvaluator eval(p, 0.01, true);
  ContactInput c{};
  c.delx = 0.99;
  c.rsq = c.delx * c.delx;
  c.radi = c.radj = 0.5;
  c.meff = 0.5;
  c.vr3 = 1.0;  // fast sliding: the dashpot alone exceeds the cap
  double shear[3] = {0, 0, 0};
  ContactOutput out{};
  eval(c, shear, out);
  const double ft = std::hypot(out.fy, out.fz);
  EXPECT_NEAR(ft, p.mu_s * std::fabs(out.ccel * std::sqrt(c.rsq)), 1e-15);
}

// In LAMMPS the torque arm is the radius, not the distance to the contact point, so spin
// plus orbital angular momentum changes by exactly -delta n x F_t per contact and unit time.
// A sign or radius error in the torques breaks this balance.
TEST(ObliqueCollision, CapHoldsAndAngularMomentumBalances) {
  ContactParams contact;
  contact.mu_s = 0.3;
  const double dt = collision_time(contact) / 200;
  Simulation sim =
      two_spheres({9.0, 9.8, 10}, {0.02, 0.005, 0.001}, {10.0, 10.2, 10.1}, {-0.02, -0.004, 0}, contact, dt);
  long contact_steps = 0, sliding_steps = 0;
  Vec3 l_prev = testing::angular_momentum(sim.particles());
  auto balance = [](const Particles& p) {
    // del x F_0 + torque_0 + torque_1: the rate of change of the total angular momentum.
    return Vec3((position(p, 0) - position(p, 1)).cross(force(p, 0)) + torque(p, 0) + torque(p, 1));
  };
  Vec3 g_prev = balance(sim.particles());
  for (int s = 0; s < 4000; ++s) {
    sim.step(true);
    const Particles& p = sim.particles();
    const Vec3 del = position(p, 0) - position(p, 1);
    const double r = del.norm();
    const Vec3 n = del / r;
    const Vec3 f = force(p, 0);
    const Vec3 fn = f.dot(n) * n;
    const Vec3 ft = f - fn;
    const Vec3 g = balance(p);
    if (sim.last_tally().overlaps > 0) {
      ++contact_steps;
      sliding_steps += sim.last_tally().sliding;
      EXPECT_LE(ft.norm(), contact.mu_s * fn.norm() * (1 + 1e-12));
      const double delta = 1.0 - r;
      const Vec3 expected = -delta * n.cross(ft);
      EXPECT_NEAR((g - expected).norm(), 0, 1e-12 * f.norm() + 1e-18);
    } else {
      EXPECT_EQ(f.norm(), 0.0);
      EXPECT_EQ(torque(p, 0).norm(), 0.0);
    }
    // Velocity-Verlet changes L by dt/2 (G_n + G_n+1) per step and nothing else.
    const Vec3 l = testing::angular_momentum(p);
    EXPECT_NEAR((l - l_prev - 0.5 * dt * (g_prev + g)).norm(), 0, 1e-15);
    l_prev = l;
    g_prev = g;
  }
  EXPECT_GT(contact_steps, 100);
  EXPECT_GT(sliding_steps, 10) << "the collision should slide for part of its duration";
  // Friction converted some sliding into spin.
  EXPECT_GT(testing::spin(sim.particles(), 0).norm(), 1e-4);
}

}  // namespace
}  // namespace flowarrest
