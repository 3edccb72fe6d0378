// Stress-controlled cell dynamics: the extended-system invariants and the integrator's
// structure, on short runs of a dense packing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/cell_dynamics.h"
#include "engine/lammps_data.h"
#include "engine/observables.h"
#include "engine/simulation.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

SystemState dense_packing() {
  return read_lammps_data(testing::source_path("tests/lammps/data.parity"));
}

// Elastic, frictionless contacts: nothing dissipates.
ContactParams conservative_contacts() {
  ContactParams c;
  c.nu_n = c.nu_t = c.mu_s = 0;
  return c;
}

Simulation stressed(SystemState s, const ContactParams& contact, const StressControlled& control,
                    double dt_over_tc) {
  SimulationParams params;
  params.contact = contact;
  params.dt = dt_over_tc * collision_time(contact);
  params.protocol = control;
  return Simulation(std::move(s.particles), s.box, params);
}

// The packing's own pressure is about 6e-3; a lower p_a and a shear stress make the cell
// dilate and shear while particles exchange energy with it.
StressControlled dilating_shear(CellDof dof) {
  StressControlled c;
  c.pressure = 3e-3;
  c.stress_ratio = 0.3;
  c.cell_dof = dof;
  return c;
}

double max_energy_error(const StressControlled& control, double dt_over_tc, double duration) {
  Simulation sim = stressed(dense_packing(), conservative_contacts(), control, dt_over_tc);
  const ExtendedEnergy e0 = sim.extended_energy();
  // The energy that moves between particles, contacts and cell sets the scale.
  const double scale = e0.kinetic + e0.potential;
  double worst = 0, exchanged = 0;
  const long steps = std::lround(duration / dt_over_tc);
  for (long s = 0; s < steps; ++s) {
    sim.step(true);
    const ExtendedEnergy e = sim.extended_energy();
    worst = std::max(worst, std::fabs(e.total() - e0.total()) / scale);
    exchanged = std::max(exchanged, std::fabs(e.pressure_volume - e0.pressure_volume) / scale);
  }
  EXPECT_GT(exchanged, 0.05) << "the cell should do work on the particles";
  return worst;
}

// Particle kinetic + potential energy, cell kinetic energy and p_a V, minus the work of the
// applied shear stress, is conserved up to the integrator's O(dt^2) error.
TEST(StressControl, ExtendedEnergyIsConservedToSecondOrder) {
  for (CellDof dof : {CellDof::kVolumeAndShear, CellDof::kAll}) {
    const double coarse = max_energy_error(dilating_shear(dof), 0.02, 20);
    const double fine = max_energy_error(dilating_shear(dof), 0.01, 20);
    EXPECT_LT(coarse, 2e-3) << to_string(dof);
    EXPECT_GT(coarse / fine, 3.0) << to_string(dof) << ": " << coarse << " vs " << fine;
    EXPECT_LT(coarse / fine, 5.5) << to_string(dof) << ": " << coarse << " vs " << fine;
  }
}

// Reversing every velocity and the cell's rate retraces the trajectory: the step is a
// palindrome of exact sub-flows.
TEST(StressControl, StepIsTimeReversible) {
  Simulation sim = stressed(dense_packing(), conservative_contacts(), dilating_shear(CellDof::kAll), 0.02);
  const Particles start = sim.particles();
  const TriclinicBox box0 = sim.box();
  sim.run(300);
  const std::size_t first = testing::index_of(sim.particles(), start.id[0]);
  ASSERT_GT((testing::position(sim.particles(), first) - testing::position(start, 0)).norm(), 1e-3);
  ASSERT_EQ(sim.flips(), 0);
  sim.reverse_motion();
  sim.run(300);
  double worst = 0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    const std::size_t now = testing::index_of(sim.particles(), start.id[i]);
    const Vec3 d = sim.box().minimum_image(testing::position(sim.particles(), now) - testing::position(start, i));
    worst = std::max(worst, d.norm());
  }
  // Rounding grows through the chaotic dynamics, but stays far below a step's displacement.
  EXPECT_LT(worst, 1e-8);
  EXPECT_NEAR((sim.box().h() - box0.h()).norm(), 0, 1e-8);
}

TEST(StressControl, CellStaysUpperTriangularAndTiltsRespond) {
  Simulation sim = stressed(dense_packing(), ContactParams{}, dilating_shear(CellDof::kAll), 0.02);
  const double xy0 = sim.box().xy();
  for (int s = 0; s < 500; ++s) {
    sim.step();
    const Mat3& h = sim.box().h();
    ASSERT_EQ(h(1, 0), 0.0);
    ASSERT_EQ(h(2, 0), 0.0);
    ASSERT_EQ(h(2, 1), 0.0);
    const Mat3 l = sim.velocity_gradient();
    ASSERT_EQ(l(1, 0), 0.0);
    ASSERT_EQ(l(2, 0), 0.0);
    ASSERT_EQ(l(2, 1), 0.0);
  }
  EXPECT_GT(sim.box().xy(), xy0) << "tau_a > 0 must make the xy tilt grow";
}

TEST(StressControl, VolumeAndShearMovesTheDiagonalAsOne) {
  Simulation sim = stressed(dense_packing(), ContactParams{}, dilating_shear(CellDof::kVolumeAndShear), 0.02);
  const Vec3 l0(sim.box().lx(), sim.box().ly(), sim.box().lz());
  sim.run(500);
  const Vec3 l(sim.box().lx(), sim.box().ly(), sim.box().lz());
  EXPECT_GT(std::fabs(l[0] / l0[0] - 1), 1e-4) << "the cell should dilate";
  EXPECT_NEAR(l[1] / l0[1], l[0] / l0[0], 1e-12);
  EXPECT_NEAR(l[2] / l0[2], l[0] / l0[0], 1e-12);
}

TEST(CellDynamics, ExponentialOfUpperTriangular) {
  Mat3 a;
  a << 0.3, -1.2, 0.7, 0, -0.5, 2.0, 0, 0, 0.1;
  const Mat3 e = upper_triangular_exp(a);
  // exp(a) exp(-a) = 1, the diagonal is exp of the diagonal, and for a nilpotent matrix the
  // series stops at the square.
  EXPECT_NEAR((e * upper_triangular_exp(-a) - Mat3::Identity()).norm(), 0, 1e-14);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(e(k, k), std::exp(a(k, k)), 1e-14);
  Mat3 n;
  n << 0, 0.4, -0.3, 0, 0, 0.8, 0, 0, 0;
  EXPECT_NEAR((upper_triangular_exp(n) - (Mat3::Identity() + n + n * n / 2)).norm(), 0, 1e-15);
  // A case the squaring branch handles.
  Mat3 big = 3 * a;
  EXPECT_NEAR((upper_triangular_exp(big) * upper_triangular_exp(-big) - Mat3::Identity()).norm(), 0, 1e-11);
}

// A non-finite argument gives NaN at once (it used to halve an infinite norm forever), and a
// huge finite one ends too.
TEST(CellDynamics, ExponentialOfNonFiniteOrHugeMatrixTerminates) {
  for (double bad : {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    Mat3 a = Mat3::Zero();
    a(0, 1) = bad;
    EXPECT_TRUE(upper_triangular_exp(a).array().isNaN().all()) << bad;
  }
  Mat3 huge = Mat3::Zero();
  huge(0, 0) = 1e300;
  EXPECT_FALSE(upper_triangular_exp(huge).allFinite());
  // Powers of two at the scaling boundary keep exp(a) exp(-a) = 1.
  for (double norm : {0.5, 1.0, 2.0, 0.75, 3.0}) {
    Mat3 a = Mat3::Zero();
    a(0, 0) = norm;
    EXPECT_NEAR(upper_triangular_exp(a)(0, 0), std::exp(norm), 1e-14 * std::exp(norm)) << norm;
  }
}

Simulation two_free_particles(DriveStress drive) {
  Particles p;
  p.add(1, 1, 0.5, kUnitDensity, 2, 2, 2);
  p.add(2, 1, 0.5, kUnitDensity, 7, 7, 7);
  p.vx = {1.0, -1.0};  // kinetic stress diag(2, 0, 0), 2K = 2
  StressControlled control;
  control.pressure = 0;
  control.cell_dof = CellDof::kAll;
  control.drive_stress = drive;
  SimulationParams params;
  params.dt = 1e-3;
  params.protocol = control;
  return Simulation(std::move(p), TriclinicBox::cubic(10), params);
}

// Without contacts or applied stress, only the MTK term (2K/3N) 1 and the kinetic stress drive
// the cell. A contact-only drive drops the kinetic stress but keeps the MTK term, which moves
// the yy and zz components (the kinetic stress has none) as much as under the full drive.
TEST(StressControl, ContactDriveKeepsTheMtkTerm) {
  Simulation contact = two_free_particles(DriveStress::kContact);
  Simulation full = two_free_particles(DriveStress::kContactAndKinetic);
  contact.step();
  full.step();
  const Mat3 lc = contact.velocity_gradient(), lf = full.velocity_gradient();
  EXPECT_GT(lc(1, 1), 0);
  EXPECT_EQ(lc(1, 1), lc(2, 2));
  EXPECT_NEAR(lc(1, 1), lf(1, 1), 1e-3 * lf(1, 1));
  EXPECT_NEAR(lc(0, 0), lc(1, 1), 1e-3 * lc(1, 1)) << "no kinetic stress along x";
  EXPECT_GT(lf(0, 0), 5 * lf(1, 1)) << "the full drive adds the kinetic stress";
}

TEST(CellDynamics, RotationalKineticTensorIsTheSpinsSumOfIww) {
  Particles p;
  p.add(1, 1, 0.5, kUnitDensity, 2, 2, 2);
  p.add(2, 1, 0.25, kUnitDensity, 7, 7, 7);
  p.wx = {1.0, 0.0};
  p.wy = {2.0, 4.0};
  p.wz = {0.0, -1.0};
  const double i1 = kInertiaFactor * p.mass[0] * 0.25, i2 = kInertiaFactor * p.mass[1] * 0.0625;
  const Mat3 k = rotational_kinetic_tensor(p);
  EXPECT_DOUBLE_EQ(k(0, 0), i1);
  EXPECT_DOUBLE_EQ(k(0, 1), 2 * i1);
  EXPECT_DOUBLE_EQ(k(1, 0), 2 * i1);
  EXPECT_DOUBLE_EQ(k(1, 1), 4 * i1 + 16 * i2);
  EXPECT_DOUBLE_EQ(k(1, 2), -4 * i2);
  EXPECT_DOUBLE_EQ(k(2, 2), i2);
  EXPECT_EQ(k(0, 2), 0.0);
}

// LAMMPS's barostat counts the spins: sum I w w in the drive and their energy in the MTK term.
// One particle spinning about z, none moving: under LAMMPS's drive the zz rate is driven by
// I w^2 (1 + 1/(3N)) and xx, yy by I w^2 / (3N) alone, a ratio of 1 / (3N + 1) = 1/7 for N = 2;
// the drive of m v v alone leaves the cell at rest.
TEST(StressControl, LammpsDriveCountsTheSpins) {
  auto spinning = [](DriveStress drive) {
    Simulation sim = two_free_particles(drive);
    sim.mutable_particles().vx = {0.0, 0.0};
    sim.mutable_particles().wz = {3.0, 0.0};
    return sim;
  };
  Simulation lammps = spinning(DriveStress::kContactKineticAndRotational);
  Simulation full = spinning(DriveStress::kContactAndKinetic);
  lammps.step();
  full.step();
  const Mat3 l = lammps.velocity_gradient();
  EXPECT_GT(l(0, 0), 0);
  EXPECT_EQ(l(0, 0), l(1, 1));
  EXPECT_NEAR(l(0, 0) / l(2, 2), 1.0 / 7.0, 1e-12);
  EXPECT_EQ(full.velocity_gradient(), Mat3::Zero());
}

// Compaction under shear: the applied shear work is integrated exactly over each cell move,
// so the extended energy stays second-order accurate while the volume shrinks.
TEST(StressControl, ExtendedEnergyIsConservedToSecondOrderUnderCompaction) {
  StressControlled c = dilating_shear(CellDof::kVolumeAndShear);
  c.pressure = 1.5e-2;  // above the packing's own 6e-3
  c.stress_ratio = 0.5;
  const double coarse = max_energy_error(c, 0.02, 20);
  const double fine = max_energy_error(c, 0.01, 20);
  EXPECT_LT(coarse, 2e-3);
  EXPECT_GT(coarse / fine, 3.0) << coarse << " vs " << fine;
  EXPECT_LT(coarse / fine, 5.5) << coarse << " vs " << fine;
}

TEST(CellDynamics, AppliedStressAndProjection) {
  StressControlled s;
  s.pressure = 2e-4;
  s.stress_ratio = 0.5;
  const Mat3 sigma = applied_stress(s);
  EXPECT_EQ(sigma(0, 0), 2e-4);
  EXPECT_EQ(sigma(0, 1), -1e-4);
  EXPECT_EQ(sigma(1, 0), -1e-4);
  EXPECT_EQ(sigma(0, 2), 0.0);
  Mat3 m;
  m << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  const Mat3 vs = project_onto_cell_dof(m, CellDof::kVolumeAndShear);
  EXPECT_EQ(vs(0, 0), 5.0);
  EXPECT_EQ(vs(2, 2), 5.0);
  EXPECT_EQ(vs(0, 2), 3.0);
  EXPECT_EQ(vs(2, 0), 0.0);
  const Mat3 all = project_onto_cell_dof(m, CellDof::kAll);
  EXPECT_EQ(all(1, 1), 5.0);
  EXPECT_EQ(all(2, 2), 9.0);
  EXPECT_EQ(all(1, 0), 0.0);
}

}  // namespace
}  // namespace flowarrest
