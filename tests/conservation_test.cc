// Conservation laws of the fixed-cell integrator in many-particle runs.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/observables.h"
#include "engine/random_start.h"
#include "engine/simulation.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

Simulation moving_gas(const ContactParams& contact, double dt, long n, double phi) {
  RandomStartSpec spec;
  spec.n = n;
  spec.phi = phi;
  spec.seed = 11;
  RandomStart start = make_random_start(spec);
  testing::randomize_motion(start.particles, 0.05, 0.05, 5);
  SimulationParams params;
  params.contact = contact;
  params.dt = dt;
  Simulation sim(std::move(start.particles), start.box, params);
  sim.refresh();
  return sim;
}

TEST(Conservation, LinearMomentumInAPeriodicFrictionalGas) {
  ContactParams contact;  // defaults: damped and frictional
  Simulation sim = moving_gas(contact, 0.02 * collision_time(contact), 400, 0.3);
  const Vec3 p0 = testing::linear_momentum(sim.particles());
  double scale = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    scale += sim.particles().mass[i] * testing::velocity(sim.particles(), i).norm();
  }
  long contacts = 0;
  for (int s = 0; s < 3000; ++s) {
    sim.step(true);
    contacts += sim.last_tally().contacts;
  }
  EXPECT_GT(contacts, 1000);
  // Pair forces are applied as equal and opposite sums: only rounding changes the momentum.
  EXPECT_LT((testing::linear_momentum(sim.particles()) - p0).norm(), 1e-12 * scale);
}

// A free cluster far from the cell's faces: no pair crosses a periodic boundary, so orbital
// angular momentum is well defined. Normal forces, damped ones included, are central, and
// velocity-Verlet's kicks and drifts each conserve the angular momentum of central forces.
TEST(Conservation, AngularMomentumOfAFrictionlessClusterWithDamping) {
  ContactParams contact;
  contact.mu_s = 0;
  contact.nu_t = 0;
  Particles p;
  Random rng(3);
  const Vec3 centre(15, 15, 15);
  while (p.size() < 150) {
    const Vec3 r = centre + Vec3(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    bool free = (r - centre).norm() < 5;
    for (std::size_t j = 0; j < p.size() && free; ++j) free = (r - testing::position(p, j)).norm() > 1.1;
    if (free) p.add(static_cast<long>(p.size()) + 1, 1, rng.uniform(0.45, 0.55), kUnitDensity, r[0], r[1], r[2]);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Inward motion with a swirl, so that the cluster collides and carries angular momentum.
    const Vec3 r = testing::position(p, i) - centre;
    const Vec3 v = -0.02 * r + 0.01 * Vec3::UnitZ().cross(r);
    p.vx[i] = v[0];
    p.vy[i] = v[1];
    p.vz[i] = v[2];
  }
  SimulationParams params;
  params.contact = contact;
  params.dt = 0.02 * collision_time(contact);
  Simulation sim(std::move(p), TriclinicBox::cubic(30), params);
  const Vec3 l0 = testing::angular_momentum(sim.particles());
  ASSERT_GT(l0.norm(), 1.0);
  long contacts = 0;
  for (int s = 0; s < 2000; ++s) {
    sim.step(true);
    contacts += sim.last_tally().contacts;
  }
  EXPECT_GT(contacts, 1000);
  EXPECT_LT((testing::angular_momentum(sim.particles()) - l0).norm(), 1e-12 * l0.norm());
}

struct EnergyDrift {
  double max_relative_error;
  long contacts;
};

EnergyDrift energy_error(double dt_over_tc) {
  ContactParams contact;
  contact.nu_n = contact.nu_t = contact.mu_s = 0;
  const double tc = collision_time(contact);
  Simulation sim = moving_gas(contact, dt_over_tc * tc, 300, 0.3);
  auto energy = [&] {
    const Sample s = take_sample(sim);
    return s.kinetic_translational + s.kinetic_rotational + s.potential;
  };
  const double e0 = energy();
  EnergyDrift d{0, 0};
  const long steps = std::lround(20 / dt_over_tc);  // 20 collision times
  for (long s = 0; s < steps; ++s) {
    sim.step(true);
    d.contacts += sim.last_tally().contacts;
    d.max_relative_error = std::max(d.max_relative_error, std::fabs(energy() / e0 - 1));
  }
  return d;
}

// Elastic frictionless spheres conserve energy up to velocity-Verlet's O(dt^2) fluctuation.
// The error of one chaotic trajectory is noisy from one dt to the next (collisions resolve
// differently), so the order is the least-squares slope of log(error) over four halvings of
// dt; a first-order scheme would give 1 and a third-order one 3.
TEST(Conservation, ElasticEnergyErrorShrinksAsDtSquared) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double dts[] = {0.04, 0.02, 0.01, 0.005};
  for (std::size_t k = 0; k < std::size(dts); ++k) {
    const double dt = dts[k];
    const EnergyDrift d = energy_error(dt);
    ASSERT_GT(d.contacts, 1000);
    ASSERT_GT(d.max_relative_error, 0);
    if (k == 1) {
      EXPECT_LT(d.max_relative_error, 1e-3);  // the default step, 0.02 t_c
    }
    const double x = std::log(dt), y = std::log(d.max_relative_error);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double n = std::size(dts);
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(slope, 2.0, 0.3);
}

}  // namespace
}  // namespace flowarrest
