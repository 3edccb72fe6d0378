// Samples from a LAMMPS thermo table: the stress invariants, and the strain rate from finite
// differences of the cell, against analytic cell motions, through a box flip.
#include "engine/thermo_samples.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <initializer_list>
#include <string>

#include "engine/particles.h"

namespace flowarrest {
namespace {

struct Cell {
  double lx, ly, lz, xy, xz, yz;
};

// A table with every column thermo_samples needs (and one it ignores), one row every dt from
// t = 0, the cell given by `cell`, and a fixed contact stress.
ThermoTable table_of(int rows, double dt, const std::function<Cell(int)>& cell) {
  ThermoTable t;
  t.source = "synthetic.log";
  t.header_line = 3;
  t.columns = {"Step", "Time", "KinEng"};
  for (const char* name : kThermoSampleColumns) {
    if (std::string(name) != "Step" && std::string(name) != "Time") t.columns.push_back(name);
  }
  for (int k = 0; k < rows; ++k) {
    const Cell c = cell(k);
    t.rows.push_back({100.0 * k, dt * k, 1e-9, c.lx, c.ly, c.lz, c.xy, c.xz, c.yz,
                      // c_vir[1..6]: xx yy zz xy xz yz
                      1.1e-4, 1.0e-4, 0.9e-4, -3e-5, 1e-6, 0, 0.59, 4.25});
    t.lines.push_back(4 + k);
  }
  return t;
}

// Simple shear of the xy tilt at engineering rate e in a cell with constant xz and yz tilts:
// H-dot has only its xy entry, e ly, so L = H-dot H^-1 has L_xy = e and L_xz = -e yz / lz,
// whatever xy is, and the finite difference is exact. The tilt is flipped by -lx once it
// passes 0.6 lx, as LAMMPS does, between rows 10 and 11.
constexpr double kRate = 0.004, kDt = 5;
Cell sheared(int k) {
  double xy = 4.0 + kRate * 10 * kDt * k;
  if (xy > 6.1) xy -= 10;
  return {10, 10, 8, xy, 0.5, -0.3};
}

TEST(ThermoSamples, StrainRateOfSimpleShearThroughAFlip) {
  const ThermoSamples s = thermo_samples(table_of(21, kDt, sheared));
  // Row 11 ends the interval of the flip and is left out.
  ASSERT_EQ(s.samples.size(), 20u);
  EXPECT_EQ(s.flip_intervals, 1);
  EXPECT_EQ(s.samples[10].step, 1000);
  EXPECT_EQ(s.samples[11].step, 1200);
  EXPECT_EQ(s.samples[10].flips, 0);
  EXPECT_EQ(s.samples[11].flips, 1);
  // gdot = sqrt(D : D / 2) with D_xy = e / 2 and D_xz = -e yz / (2 lz).
  const double gdot = kRate / 2 * std::sqrt(1 + 0.3 * 0.3 / 64);
  for (const Sample& x : s.samples) {
    EXPECT_NEAR(x.strain_rate, gdot, 1e-12 * gdot) << "step " << x.step;
    EXPECT_NEAR(x.velocity_gradient(0, 1), kRate, 1e-12 * kRate) << "step " << x.step;
    EXPECT_NEAR(x.velocity_gradient(0, 2), kRate * 0.3 / 8, 1e-12 * kRate) << "step " << x.step;
    EXPECT_NEAR(x.velocity_gradient(1, 1), 0, 1e-12 * kRate) << "step " << x.step;
  }
}

TEST(ThermoSamples, IsotropicDilationToSecondOrder) {
  // l = l0 exp(eps t): the midpoint difference gives (2 / dt) tanh(eps dt / 2), eps to
  // relative (eps dt)^2 / 12.
  const double eps = 2e-3, dt = 5;
  const ThermoSamples s = thermo_samples(table_of(6, dt, [&](int k) {
    const double l = 12 * std::exp(eps * dt * k);
    return Cell{l, l, l, 0, 0, 0};
  }));
  ASSERT_EQ(s.samples.size(), 6u);
  const double tolerance = std::pow(eps * dt, 2) / 12 * 1.01;
  for (const Sample& x : s.samples) {
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(x.velocity_gradient(a, a), eps, tolerance * eps);
    // D = eps 1: sqrt(D : D / 2) = sqrt(3 / 2) eps.
    EXPECT_NEAR(x.strain_rate, std::sqrt(1.5) * eps, tolerance * eps * 2);
  }
}

TEST(ThermoSamples, StressPhiAndZAsPrinted) {
  const ThermoSamples s = thermo_samples(table_of(3, kDt, sheared));
  const Sample& x = s.samples[1];
  EXPECT_EQ(x.step, 100);
  EXPECT_EQ(x.time, kDt);
  EXPECT_EQ(x.phi, 0.59);
  EXPECT_EQ(x.coordination, 4.25);
  EXPECT_EQ(x.stress(0, 1), -3e-5);
  EXPECT_EQ(x.stress(1, 0), -3e-5);
  EXPECT_EQ(x.stress(0, 2), 1e-6);
  EXPECT_EQ(x.stress(2, 2), 0.9e-4);
  EXPECT_NEAR(x.pressure, 1e-4, 1e-18);
  // tau = sqrt(tau_D : tau_D / 2): diagonal deviators +-1e-5 and 0, off-diagonals -3e-5, 1e-6.
  const double tau = std::sqrt((1e-10 + 1e-10) / 2 + 9e-10 + 1e-12);
  EXPECT_NEAR(x.shear_stress, tau, 1e-12 * tau);
  EXPECT_NEAR(x.stress_ratio, tau / 1e-4, 1e-12);
  EXPECT_DOUBLE_EQ(x.inertial_number, x.strain_rate * std::sqrt(kUnitDensity / x.pressure));
  EXPECT_DOUBLE_EQ(x.volume, 10 * 10 * 8);
  EXPECT_EQ(x.xz, 0.5);
}

// thermo_samples fails with a one-line LammpsLogError holding every fragment.
void expect_thermo_error(const ThermoTable& t, std::initializer_list<std::string> fragments) {
  try {
    thermo_samples(t);
    ADD_FAILURE() << "no error";
  } catch (const LammpsLogError& e) {
    for (const std::string& fragment : fragments) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
          << "'" << fragment << "' missing from: " << e.what();
    }
  }
}

TEST(ThermoSamples, AMissingColumnIsNamed) {
  ThermoTable t = table_of(3, kDt, sheared);
  t.columns[t.columns.size() - 1] = "v_coord";
  expect_thermo_error(t, {"synthetic.log:3:", "no column 'v_z'", "in.crosscheck"});
}

TEST(ThermoSamples, OneRowHasNoStrainRate) {
  expect_thermo_error(table_of(1, kDt, sheared), {"synthetic.log:", "1 thermo row", "at least two"});
}

TEST(ThermoSamples, TimeMustIncrease) {
  ThermoTable t = table_of(3, kDt, sheared);
  t.rows[2][1] = t.rows[1][1];
  expect_thermo_error(t, {"synthetic.log:6:", "column 'Time'", "line 5"});
}

}  // namespace
}  // namespace flowarrest
