// The batched contact loop (contact_forces.h) against the plain reference loop
// (reference_contact_forces.h) on a dense, sheared, frictional packing with live contact
// history: forces, torques, the updated history and every tally agree. The batched loop sums
// each particle's own pairs before adding them, so the two associate a force's terms
// differently: the tolerance is a few ulps of the RMS force, far below any algorithmic
// difference (a wrong sign or a lost pair changes forces at the 1e-2 level).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/contact_forces.h"
#include "engine/lammps_data.h"
#include "engine/testing/reference_contact_forces.h"
#include "engine/simulation.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

constexpr double kTolerance = 1e-13;  // relative to the RMS value

double rms(const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& c) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * a[i] + b[i] * b[i] + c[i] * c[i];
  return std::sqrt(s / (3.0 * a.size()));
}

void expect_close(const std::vector<double>& ours, const std::vector<double>& reference, double scale,
                  const char* what) {
  ASSERT_EQ(ours.size(), reference.size());
  double worst = 0;
  for (std::size_t i = 0; i < ours.size(); ++i) worst = std::max(worst, std::fabs(ours[i] - reference[i]));
  EXPECT_LE(worst, kTolerance * scale) << what << ": worst " << worst << ", scale " << scale;
}

// A live state: the LAMMPS parity packing after some steps of rate-controlled shear, so that
// the list holds touching, sliding and separated pairs with non-zero history.
Simulation sheared_packing() {
  const SystemState state = read_lammps_data(testing::source_path("tests/lammps/data.parity"));
  SimulationParams params;
  params.dt = 0.045;
  params.skin = 0.2;
  params.protocol = RateControlledShear{.shear_rate = 0.01};
  Simulation sim(state.particles, state.box, params);
  for (int s = 0; s < 100; ++s) sim.step(false);
  return sim;
}

void compare_loops(bool update_history, ContactVelocity mode, Prefetch prefetch = Prefetch::kAuto) {
  Simulation sim = sheared_packing();
  ContactParams contact = sim.params().contact;
  contact.contact_velocity = mode;
  const ForceCall call{&contact, sim.params().dt, update_history, sim.velocity_gradient()};
  ASSERT_NE(call.velocity_gradient, Mat3::Zero());

  Particles ours = sim.particles(), reference = sim.particles();
  NeighborList our_list = sim.neighbor_list(), reference_list = sim.neighbor_list();
  ContactTally our_tally, reference_tally;
  ContactForces forces(prefetch);
  forces.compute(ours, sim.box(), our_list, call, &our_tally, TallyLevel::kFull);
  testing::reference_contact_forces(reference, sim.box(), reference_list, call, &reference_tally, TallyLevel::kFull);

  ASSERT_GT(reference_tally.contacts, 500);
  ASSERT_GT(reference_tally.sliding, 10);
  ASSERT_LT(reference_tally.overlaps, static_cast<long>(reference_list.num_pairs()));  // some pairs apart
  const double f = rms(reference.fx, reference.fy, reference.fz);
  const double t = rms(reference.tx, reference.ty, reference.tz);
  expect_close(ours.fx, reference.fx, f, "fx");
  expect_close(ours.fy, reference.fy, f, "fy");
  expect_close(ours.fz, reference.fz, f, "fz");
  expect_close(ours.tx, reference.tx, t, "tx");
  expect_close(ours.ty, reference.ty, t, "ty");
  expect_close(ours.tz, reference.tz, t, "tz");

  std::vector<double> our_history, reference_history;
  int live = 0;
  for (std::size_t k = 0; k < reference_list.num_pairs(); ++k) {
    for (int q = 0; q < 3; ++q) {
      our_history.push_back(our_list.shear(static_cast<int>(k))[q]);
      reference_history.push_back(reference_list.shear(static_cast<int>(k))[q]);
    }
    live += reference_history.back() != 0;
  }
  ASSERT_GT(live, 500);
  double h = 0;
  for (double v : reference_history) h = std::max(h, std::fabs(v));
  expect_close(our_history, reference_history, h, "history");

  EXPECT_EQ(our_tally.contacts, reference_tally.contacts);
  EXPECT_EQ(our_tally.overlaps, reference_tally.overlaps);
  EXPECT_EQ(our_tally.sliding, reference_tally.sliding);
  EXPECT_NEAR(our_tally.potential_energy, reference_tally.potential_energy,
              kTolerance * reference_tally.potential_energy);
  const double v = reference_tally.virial.norm();
  EXPECT_LE((our_tally.virial - reference_tally.virial).norm(), kTolerance * v);
  EXPECT_LE((our_tally.normals - reference_tally.normals).norm(), kTolerance * reference_tally.normals.norm());
}

TEST(ContactForces, BatchedLoopMatchesTheReferenceWithFullContactVelocity) {
  compare_loops(true, ContactVelocity::kFull);
}

TEST(ContactForces, BatchedLoopMatchesTheReferenceWithPeculiarContactVelocity) {
  compare_loops(true, ContactVelocity::kPeculiar);
}

TEST(ContactForces, BatchedLoopMatchesTheReferenceInTheSetUpCall) {
  compare_loops(false, ContactVelocity::kFull);
}

// The packing is small enough that kAuto does not prefetch: this is the path larger systems take.
TEST(ContactForces, BatchedLoopMatchesTheReferenceWhenPrefetching) {
  compare_loops(true, ContactVelocity::kFull, Prefetch::kAlways);
}

TEST(ContactForces, PrefetchingChangesNoBit) {
  Simulation sim = sheared_packing();
  const ForceCall call{&sim.params().contact, sim.params().dt, true, sim.velocity_gradient()};
  Particles a = sim.particles(), b = sim.particles();
  NeighborList la = sim.neighbor_list(), lb = sim.neighbor_list();
  ContactTally ta, tb;
  ContactForces(Prefetch::kAlways).compute(a, sim.box(), la, call, &ta, TallyLevel::kFull);
  ContactForces(Prefetch::kNever).compute(b, sim.box(), lb, call, &tb, TallyLevel::kFull);
  for (const auto member : {&Particles::fx, &Particles::fy, &Particles::fz, &Particles::tx, &Particles::ty, &Particles::tz}) {
    EXPECT_EQ(a.*member, b.*member);
  }
  for (std::size_t k = 0; k < la.num_pairs(); ++k) {
    for (int q = 0; q < 3; ++q) ASSERT_EQ(la.shear(static_cast<int>(k))[q], lb.shear(static_cast<int>(k))[q]) << k;
  }
  EXPECT_EQ(ta.virial, tb.virial);
  EXPECT_EQ(ta.contacts, tb.contacts);
  EXPECT_EQ(ta.potential_energy, tb.potential_energy);
}

TEST(ContactForces, VirialAloneMatchesTheFullTally) {
  Simulation sim = sheared_packing();
  const ForceCall call{&sim.params().contact, sim.params().dt, true, sim.velocity_gradient()};
  Particles a = sim.particles(), b = sim.particles();
  NeighborList la = sim.neighbor_list(), lb = sim.neighbor_list();
  ContactTally full, virial_only;
  ContactForces forces;
  forces.compute(a, sim.box(), la, call, &full, TallyLevel::kFull);
  forces.compute(b, sim.box(), lb, call, &virial_only, TallyLevel::kVirial);
  EXPECT_EQ(full.virial, virial_only.virial);
  EXPECT_EQ(virial_only.contacts, 0);
  EXPECT_EQ(a.fx, b.fx);
}

// The engine's memory is set by the particles and the pairs, not by the steps: over a long
// sheared run with flips and rebuilds it settles and then stays put. The run is deterministic,
// so a pass is not luck.
TEST(EngineMemory, DoesNotGrowOverALongRun) {
  const SystemState state = read_lammps_data(testing::source_path("tests/lammps/data.parity"));
  SimulationParams params;
  params.dt = 0.045;
  params.protocol = RateControlledShear{.shear_rate = 0.02};
  Simulation sim(state.particles, state.box, params);
  sim.run(5000);
  const std::size_t settled = sim.memory_bytes();
  const long builds = sim.neighbor_list().builds();
  for (int k = 0; k < 20; ++k) {
    sim.run(1000);
    EXPECT_EQ(sim.memory_bytes(), settled) << "after " << sim.step_count() << " steps";
  }
  EXPECT_GT(sim.flips(), 0);
  EXPECT_GT(sim.neighbor_list().builds() - builds, 20);
  // Particles (17 doubles, a label and a type), the list with its history and the cell list.
  EXPECT_LT(settled / sim.particles().size(), 2000u);
}

}  // namespace
}  // namespace flowarrest
