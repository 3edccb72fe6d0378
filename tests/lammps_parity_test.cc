// Round-off parity with LAMMPS pair gran/hooke/history + fix nve/sphere on a dense, sheared,
// polydisperse triclinic packing. The reference (tests/lammps/) was made by LAMMPS itself;
// tests/lammps/make_reference.sh regenerates it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/lammps_data.h"
#include "engine/lammps_dump.h"
#include "engine/observables.h"
#include "engine/simulation.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

// in.parity: pair_style gran/hooke/history 1.0 1.0 0.5 0.25 0.3 1, timestep, neighbor 0.2.
SimulationParams lammps_params() {
  SimulationParams p;
  p.contact.k_n = 1.0;
  p.contact.k_t = 1.0;
  p.contact.nu_n = 0.5;
  p.contact.nu_t = 0.25;
  p.contact.mu_s = 0.3;
  p.dt = 0.045139735791447366;
  p.skin = 0.2;
  p.protocol = FixedCell{};
  return p;
}

// Largest difference over all atoms and components, relative to the reference's RMS value:
// single small components carry large relative rounding, the RMS sets the physical scale.
struct Comparison {
  double worst = 0;
  double rms = 0;
};

// Reference row a is the particle at index row_to_index[a] (matched by label).
Comparison compare(const DumpSnapshot& ref, const Particles& p, const std::vector<std::size_t>& row_to_index,
                   const std::string (&cols)[3], const std::vector<double>* const (&ours)[3]) {
  Comparison c;
  double sum = 0;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (int k = 0; k < 3; ++k) {
      const double r = ref.value(a, cols[k]);
      sum += r * r;
      c.worst = std::max(c.worst, std::fabs((*ours[k])[row_to_index[a]] - r));
    }
  c.rms = std::sqrt(sum / (3.0 * p.size()));
  return c;
}

void expect_parity(const DumpSnapshot& ref, const Simulation& sim, double tolerance) {
  const Particles& p = sim.particles();
  ASSERT_EQ(ref.rows.size(), p.size());
  std::vector<std::size_t> row_to_index(p.size());
  for (std::size_t a = 0; a < p.size(); ++a) {
    row_to_index[a] = testing::index_of(p, static_cast<std::int64_t>(ref.value(a, "id")));
    ASSERT_EQ(ref.value(a, "radius"), p.radius[row_to_index[a]]);
  }
  struct Field {
    const char* name;
    std::string cols[3];
    const std::vector<double>* ours[3];
  };
  const Field fields[] = {
      {"velocity", {"vx", "vy", "vz"}, {&p.vx, &p.vy, &p.vz}},
      {"angular velocity", {"omegax", "omegay", "omegaz"}, {&p.wx, &p.wy, &p.wz}},
      {"force", {"fx", "fy", "fz"}, {&p.fx, &p.fy, &p.fz}},
      {"torque", {"tqx", "tqy", "tqz"}, {&p.tx, &p.ty, &p.tz}},
  };
  for (const Field& f : fields) {
    const Comparison c = compare(ref, p, row_to_index, f.cols, f.ours);
    ASSERT_GT(c.rms, 0) << f.name;
    EXPECT_LE(c.worst, tolerance * c.rms) << f.name << ": worst " << c.worst << ", rms " << c.rms;
  }
  // Positions: LAMMPS wraps only on re-neighbouring steps, so compare modulo the lattice.
  double worst = 0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    const Vec3 r(ref.value(a, "x"), ref.value(a, "y"), ref.value(a, "z"));
    worst = std::max(worst, sim.box().minimum_image(testing::position(p, row_to_index[a]) - r).norm());
  }
  EXPECT_LE(worst, tolerance * sim.box().lx()) << "positions";
}

class LammpsParity : public ::testing::Test {
 protected:
  void SetUp() override {
    state_ = read_lammps_data(testing::source_path("tests/lammps/data.parity"));
    snapshots_ = read_lammps_dump(testing::source_path("tests/lammps/dump.parity"));
    ASSERT_EQ(snapshots_.size(), 2u);
  }
  SystemState state_;
  std::vector<DumpSnapshot> snapshots_;
};

TEST_F(LammpsParity, SetUpForcesMatch) {
  Simulation sim(state_.particles, state_.box, lammps_params());
  ASSERT_EQ(snapshots_[0].timestep, 0);
  expect_parity(snapshots_[0], sim, 1e-12);
  EXPECT_GT(sim.last_tally().contacts, 500);
}

TEST_F(LammpsParity, TwoHundredStepsOfNveSphereMatch) {
  Simulation sim(state_.particles, state_.box, lammps_params());
  const DumpSnapshot& ref = snapshots_[1];
  ASSERT_EQ(ref.timestep, 200);
  for (long s = 0; s < ref.timestep; ++s) sim.step(s + 1 == ref.timestep);
  // The reference is lively: contacts slide at the cap during the run.
  EXPECT_GT(sim.last_tally().sliding, 100);
  // Rounding from a different summation order grows to ~1e-11 relative over 200 steps
  // (docs/contact-law.md, section 8); an algorithmic difference shows up at 1e-3 or more.
  expect_parity(ref, sim, 1e-9);
  // The box is the data file's own: the cell is fixed under nve/sphere.
  EXPECT_EQ(sim.box(), state_.box);
}

}  // namespace
}  // namespace flowarrest
