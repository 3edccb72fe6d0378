// Rate-controlled simple shear at constant volume.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/lammps_data.h"
#include "engine/observables.h"
#include "engine/simulation.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

SystemState dense_packing() {
  return read_lammps_data(testing::source_path("tests/lammps/data.parity"));
}

TEST(RateControlledShear, TiltGrowsAtTheRateAndVolumeIsConstant) {
  SystemState s = dense_packing();
  const double rate = 0.01;
  SimulationParams params;
  params.protocol = RateControlledShear{rate};
  const double xy0 = s.box.xy(), ly = s.box.ly(), v0 = s.box.volume();
  Simulation sim(std::move(s.particles), s.box, params);
  const long steps = 3000;
  sim.run(steps);
  const double expected = xy0 + rate * ly * params.dt * steps;
  // Flips move the tilt by whole box lengths.
  EXPECT_NEAR(sim.box().xy() + sim.flips() * sim.box().lx(), expected, 1e-10);
  EXPECT_GE(sim.flips(), 1);
  EXPECT_NEAR(sim.box().volume(), v0, 1e-12 * v0);
  EXPECT_EQ(sim.box().xz(), s.box.xz());
}

// A free particle moves in a straight line in the laboratory: its peculiar velocity follows
// dv/dt = -L v while the cell carries its position affinely.
TEST(RateControlledShear, FreeFlightIsStraightInTheLaboratory) {
  Particles p;
  p.add(1, 1, 0.5, kUnitDensity, 10, 10, 10);
  p.add(2, 1, 0.5, kUnitDensity, 2, 2, 2);
  p.vx = {0.003, 0};
  p.vy = {0.002, 0};
  p.vz = {-0.001, 0};
  SimulationParams params;
  const double rate = 0.004;
  params.protocol = RateControlledShear{rate};
  Simulation sim(std::move(p), TriclinicBox::cubic(20), params);
  // Laboratory velocity = peculiar + L (r - lo), here (v_x + rate y, v_y, v_z).
  const Vec3 lab_velocity(0.003 + rate * 10, 0.002, -0.001);
  const long steps = 400;
  sim.run(steps);
  const Vec3 expected = Vec3(10, 10, 10) + lab_velocity * (steps * params.dt);
  const std::size_t first = testing::index_of(sim.particles(), 1);
  EXPECT_NEAR((testing::position(sim.particles(), first) - expected).norm(), 0, 1e-11);
}

TEST(RateControlledShear, ContactsResistTheShear) {
  SystemState s = dense_packing();
  SimulationParams params;
  params.protocol = RateControlledShear{0.005};
  Simulation sim(std::move(s.particles), s.box, params);
  sim.run(2000);  // past the transient
  double sxy = 0, p = 0;
  const int samples = 200;
  for (int k = 0; k < samples; ++k) {
    sim.run(9);
    sim.step(true);
    const Sample smp = take_sample(sim);
    sxy += smp.stress(0, 1) / samples;
    p += smp.pressure / samples;
  }
  // Compression positive: with dv_x/dy > 0 the contacts line up along (1,-1), so the xy
  // contact stress is negative, and it is a sizeable fraction of the pressure.
  EXPECT_GT(p, 0);
  EXPECT_LT(sxy, -0.05 * p);
}

TEST(RateControlledShear, ContactVelocityModesDifferOnlyWhenTheCellMoves) {
  auto final_state = [](ContactVelocity mode, double rate) {
    SystemState s = dense_packing();
    SimulationParams params;
    params.contact.contact_velocity = mode;
    if (rate > 0) params.protocol = RateControlledShear{rate};
    Simulation sim(std::move(s.particles), s.box, params);
    sim.run(100);
    return sim.particles();
  };
  EXPECT_EQ(final_state(ContactVelocity::kFull, 0).fx, final_state(ContactVelocity::kPeculiar, 0).fx);
  const Particles full = final_state(ContactVelocity::kFull, 0.01);
  const Particles peculiar = final_state(ContactVelocity::kPeculiar, 0.01);
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < full.size(); ++i) {
    diff += (testing::force(full, i) - testing::force(peculiar, i)).norm();
    scale += testing::force(full, i).norm();
  }
  // The affine part of the relative velocity, rate x d ~ 1e-2, is comparable to the peculiar
  // velocities here, so the forces differ at the percent level, far above rounding.
  EXPECT_GT(diff, 1e-3 * scale);
}

}  // namespace
}  // namespace flowarrest
