#include "engine/neighbor_list.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "engine/contact_forces.h"
#include "engine/internal/binary_io.h"
#include "engine/lammps_data.h"
#include "engine/random.h"
#include "engine/simulation.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

using PairSet = std::set<std::pair<int, int>>;

// Random positions (overlaps allowed) with polydisperse radii in a cell with the given tilts.
Particles random_cloud(int n, const TriclinicBox& box, std::uint64_t seed) {
  Random rng(seed);
  Particles p;
  for (int i = 0; i < n; ++i) {
    // Some points outside the primary cell, to exercise the wrap.
    const Vec3 r = box.to_cartesian(Vec3(rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 1.5)));
    p.add(i + 1, 1, rng.uniform(0.45, 0.55), kUnitDensity, r[0], r[1], r[2]);
  }
  return p;
}

// All pairs closer than r_i + r_j + skin over every image in [-2, 2]^3.
PairSet brute_force_pairs(const Particles& p, const TriclinicBox& box, double skin) {
  PairSet pairs;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 d = testing::position(p, i) - testing::position(p, j);
      const double cut = p.radius[i] + p.radius[j] + skin;
      for (int a = -2; a <= 2; ++a)
        for (int b = -2; b <= 2; ++b)
          for (int c = -2; c <= 2; ++c)
            if ((d - box.lattice_vector(a, b, c)).norm() < cut) pairs.insert({int(i), int(j)});
    }
  return pairs;
}

PairSet listed_pairs(const NeighborList& list, const Particles& p, const TriclinicBox& box) {
  PairSet pairs;
  const auto shifts = NeighborList::image_shifts(box);
  for (std::size_t i = 0; i < list.num_particles(); ++i)
    for (int k = list.begin(i); k < list.end(i); ++k) {
      const int j = list.neighbor(k);
      // The stored image must be the one within range.
      const Vec3 d = testing::position(p, i) - testing::position(p, j) - shifts[list.image(k)];
      EXPECT_LT(d.norm(), p.radius[i] + p.radius[j] + list.skin() + 1e-12);
      EXPECT_TRUE(pairs.insert({int(i), j}).second) << "pair listed twice";
    }
  return pairs;
}

TEST(NeighborList, EqualsBruteForceAtManyTilts) {
  Random rng(9);
  const double limit = 0.5 + TriclinicBox::kFlipMargin;
  // Tilts spread over the whole allowed range, plus the edges just inside the flip threshold
  // and just beyond it once flipped.
  std::vector<Vec3> tilts;
  for (int k = 0; k < 12; ++k) tilts.emplace_back(rng.uniform(-limit, limit), rng.uniform(-limit, limit), rng.uniform(-limit, limit));
  tilts.emplace_back(limit - 1e-9, limit - 1e-9, limit - 1e-9);
  tilts.emplace_back(-limit, -limit + 1e-9, -limit);
  tilts.emplace_back(limit + 1e-9, -limit - 1e-9, limit + 1e-9);  // flipped below
  for (std::size_t t = 0; t < tilts.size(); ++t) {
    const double l = 7.5;
    TriclinicBox box(Vec3(0.3, -0.2, 1.0), l, l * 1.1, l * 0.95, tilts[t][0] * l, tilts[t][1] * l, tilts[t][2] * l * 1.1);
    if (box.needs_flip()) {
      TriclinicBox flipped;
      box.flipped(&flipped);
      box = flipped;
    }
    Particles p = random_cloud(300, box, 100 + t);
    NeighborList list(0.3);
    list.build(p, box);
    EXPECT_EQ(listed_pairs(list, p, box), brute_force_pairs(p, box, 0.3)) << "tilt set " << t;
  }
}

TEST(NeighborList, SmallCellsWithFewBinsAndCellTooSmall) {
  // Two bins along each axis: the stencil must not visit a bin twice.
  const TriclinicBox box(Vec3::Zero(), 2.7, 2.8, 2.9, 0.9, -0.4, 0.5);
  Particles p = random_cloud(15, box, 4);
  NeighborList list(0.1);
  list.build(p, box);
  EXPECT_EQ(listed_pairs(list, p, box), brute_force_pairs(p, box, 0.1));
  Particles q = random_cloud(5, box, 5);
  NeighborList thick(0.5);
  EXPECT_THROW(thick.build(q, box), CellTooSmallError);
  // The message states the limit itself: twice the range (largest diameter + skin).
  Particles unit = random_cloud(5, box, 6);
  for (double& r : unit.radius) r = 0.5;
  NeighborList wide(0.3);
  try {
    wide.build(unit, TriclinicBox::cubic(2.5));
    ADD_FAILURE() << "no CellTooSmallError";
  } catch (const CellTooSmallError& e) {
    EXPECT_NE(std::string(e.what()).find("is less than 2.6 = twice the interaction range 1.3"),
              std::string::npos)
        << e.what();
  }
}

// A cell blown up far beyond the particles' extent gets a bounded number of bins and still
// lists every pair.
TEST(NeighborList, HugeCellHasBoundedBins) {
  const TriclinicBox box(Vec3::Zero(), 1e5, 1e5, 1e5, 0, 0, 0);
  Particles p = random_cloud(20, TriclinicBox::cubic(3), 8);
  NeighborList list(0.2);
  list.build(p, box);
  EXPECT_EQ(listed_pairs(list, p, box), brute_force_pairs(p, box, 0.2));
}

// Each listed pair's history by its particles' labels (lower label first; the history is the
// pair's, so listed the other way round it changes sign).
std::map<std::pair<std::int64_t, std::int64_t>, Vec3> history_of(const NeighborList& list, const Particles& p) {
  std::map<std::pair<std::int64_t, std::int64_t>, Vec3> h;
  for (std::size_t i = 0; i < list.num_particles(); ++i)
    for (int k = list.begin(i); k < list.end(i); ++k) {
      const double* s = list.shear(k);
      const std::int64_t a = p.id[i], b = p.id[static_cast<std::size_t>(list.neighbor(k))];
      const Vec3 v(s[0], s[1], s[2]);
      if (a < b) {
        h[{a, b}] = v;
      } else {
        h[{b, a}] = -v;
      }
    }
  return h;
}

// A build sorts the particles into cell order (z, then y, then x bins of width >= the list
// range), moving every column of a particle together.
TEST(NeighborList, BuildSortsParticlesIntoCellOrderKeepingEachParticleWhole) {
  const TriclinicBox box(Vec3::Zero(), 9, 10, 11, 2.0, -1.0, 0.5);
  Particles p = random_cloud(600, box, 7);
  testing::randomize_motion(p, 0.1, 0.2, 3);
  NeighborList list(0.2);
  list.build(p, box);  // wraps the points first
  const Particles before = p;
  std::reverse(p.id.begin(), p.id.end());  // scramble: a fresh order the sort must undo
  for (auto* column : {&p.radius, &p.mass, &p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) {
    std::reverse(column->begin(), column->end());
  }
  list.build(p, box);

  const Vec3 widths = box.perpendicular_widths();
  int cells[3];
  for (int k = 0; k < 3; ++k) cells[k] = static_cast<int>(std::floor(widths[k] / list.list_range()));
  long previous = -1;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 s = box.to_reduced(testing::position(p, i));
    long cell = 0;
    for (int k = 2; k >= 0; --k) cell = cell * cells[k] + std::clamp(static_cast<int>(s[k] * cells[k]), 0, cells[k] - 1);
    EXPECT_GE(cell, previous) << "particle " << i << " out of cell order";
    previous = cell;
  }
  for (std::size_t a = 0; a < before.size(); ++a) {
    const std::size_t i = testing::index_of(p, before.id[a]);
    EXPECT_EQ(testing::position(p, i), testing::position(before, a));
    EXPECT_EQ(testing::velocity(p, i), testing::velocity(before, a));
    EXPECT_EQ(testing::spin(p, i), testing::spin(before, a));
    EXPECT_EQ(p.radius[i], before.radius[a]);
    EXPECT_EQ(p.mass[i], before.mass[a]);
  }
}

// Forces before and after a flip and a rebuild are the same, and so is the contact history.
TEST(NeighborList, FlipAndRebuildPreserveForcesAndHistory) {
  // The dense, tilted LAMMPS reference packing, sheared on through a flip.
  SystemState start = read_lammps_data(testing::source_path("tests/lammps/data.parity"));
  SimulationParams params;
  params.protocol = RateControlledShear{0.05};
  Simulation sim(std::move(start.particles), start.box, params);
  // Shear through a flip, so that the state carries a tilt and a loaded history.
  for (int s = 0; s < 100000 && sim.flips() == 0; ++s) sim.step();
  ASSERT_EQ(sim.flips(), 1);
  EXPECT_LT(std::fabs(sim.box().xy()), (0.5 + TriclinicBox::kFlipMargin) * sim.box().lx());
  sim.run(50);

  Particles p = sim.particles();
  NeighborList list = sim.neighbor_list();
  const TriclinicBox box = sim.box();
  const ForceCall call{&sim.params().contact, sim.params().dt, false, sim.velocity_gradient()};
  ContactTally tally_a, tally_b;
  compute_contact_forces(p, box, list, call, &tally_a);
  const Particles forces_a = p;
  const auto history_a = history_of(list, p);

  // The same lattice in another basis: b' = b - a, as a flip of xy makes it.
  const TriclinicBox other(box.lo(), box.lx(), box.ly(), box.lz(), box.xy() - box.lx(), box.xz(), box.yz());
  list.build(p, other);
  const auto history_b = history_of(list, p);  // before a force call can rescale anything
  compute_contact_forces(p, other, list, call, &tally_b);
  ASSERT_GT(tally_a.contacts, 100);
  EXPECT_EQ(tally_a.contacts, tally_b.contacts);
  for (std::size_t a = 0; a < forces_a.size(); ++a) {
    const std::size_t i = testing::index_of(p, forces_a.id[a]);  // the rebuild reorders
    const double scale = testing::force(forces_a, a).norm() + 1e-12;
    EXPECT_NEAR((testing::force(p, i) - testing::force(forces_a, a)).norm(), 0, 1e-12 * scale);
    EXPECT_NEAR((testing::torque(p, i) - testing::torque(forces_a, a)).norm(), 0, 1e-12 * scale);
  }
  long loaded = 0;
  for (const auto& [pair, s] : history_a) {
    if (s.squaredNorm() == 0) continue;
    ++loaded;
    auto it = history_b.find(pair);
    ASSERT_NE(it, history_b.end()) << "touching pair lost in the rebuild";
    EXPECT_EQ(it->second, s);
  }
  EXPECT_GT(loaded, 50);
}

// A candidate's history is kept with the candidates between selections: a reselection, and a
// checkpoint of the list (which writes every entry's history) restored and reselected, must
// give back every entry's history to the bit, and the two ways of reading a candidate's must
// be one storage.
TEST(NeighborList, ReselectionAndCheckpointKeepEveryHistory) {
  SystemState start = read_lammps_data(testing::source_path("tests/lammps/data.parity"));
  SimulationParams params;
  params.protocol = RateControlledShear{0.05};
  Simulation sim(std::move(start.particles), start.box, params);
  sim.run(300);
  const Particles p = sim.particles();
  const TriclinicBox box = sim.box();
  NeighborList list = sim.neighbor_list();
  const auto loaded = history_of(list, p);
  long nonzero = 0;
  for (const auto& [pair, s] : loaded) nonzero += s.squaredNorm() != 0;
  ASSERT_GT(nonzero, 100);
  ASSERT_GT(list.num_candidates(), 0u);
  for (int c = 0; c < static_cast<int>(list.num_candidates()); ++c) {
    ASSERT_EQ(list.candidate_shear(c), list.shear(list.candidate(c)));
  }

  engine::internal::BinaryWriter w;
  list.save(w);  // the force calls since the last selection left the newest history with the candidates
  NeighborList restored;
  engine::internal::BinaryReader r(w.bytes());
  restored.restore(r);
  EXPECT_EQ(history_of(restored, p), loaded) << "before the selection";
  restored.select_candidates(p, box);
  EXPECT_EQ(history_of(restored, p), loaded) << "after the selection";

  list.select_candidates(p, box);
  EXPECT_EQ(history_of(list, p), loaded);
  EXPECT_EQ(restored.num_candidates(), list.num_candidates());
}

// After a step, every listed pair that touched in the step's force call (the force loop's own
// test, on the same positions) must be a contact candidate, and every other entry must have no
// history. Checked at every step of fast shear, of a compressing and shearing stress-controlled
// cell, and of a hot gas-like packing, each of which reselects the candidates many times.
void expect_candidates_hold_every_touching_pair(Simulation& sim, long steps) {
  const long selections = sim.neighbor_list().candidate_selections();
  const long builds = sim.neighbor_list().builds();
  long touching = 0;
  for (long s = 0; s < steps; ++s) {
    sim.step();
    const NeighborList& list = sim.neighbor_list();
    const Particles& p = sim.particles();
    const auto shifts = NeighborList::image_shifts(sim.box());
    for (std::size_t i = 0; i < p.size(); ++i) {
      std::set<int> candidates;
      for (int c = list.candidates_begin(i); c < list.candidates_end(i); ++c) {
        ASSERT_GE(list.candidate(c), list.begin(i));
        ASSERT_LT(list.candidate(c), list.end(i));
        if (c > list.candidates_begin(i)) {
          ASSERT_GT(list.candidate(c), list.candidate(c - 1)) << "not in list order";
        }
        candidates.insert(list.candidate(c));
      }
      for (int k = list.begin(i); k < list.end(i); ++k) {
        const int j = list.neighbor(k);
        const Vec3 d = testing::position(p, i) - testing::position(p, j) - shifts[list.image(k)];
        const double radsum = p.radius[i] + p.radius[j];
        const bool touches = d.squaredNorm() < radsum * radsum;
        touching += touches;
        if (touches) {
          ASSERT_TRUE(candidates.count(k)) << "step " << sim.step_count() << ": touching pair not a candidate";
        }
        if (!candidates.count(k)) {
          for (int q = 0; q < 3; ++q) ASSERT_EQ(list.shear(k)[q], 0.0) << "history left on a non-candidate";
        }
      }
    }
  }
  EXPECT_GT(touching, 50 * steps);
  // Reselected between rebuilds, but not at every step.
  const long reselected = sim.neighbor_list().candidate_selections() - selections - (sim.neighbor_list().builds() - builds);
  EXPECT_GT(reselected, 10);
  EXPECT_LT(sim.neighbor_list().candidate_selections() - selections, steps / 2);
  EXPECT_LT(sim.neighbor_list().num_candidates(), sim.neighbor_list().num_pairs());
}

Simulation parity_packing_under(Protocol protocol, double speed) {
  SystemState state = read_lammps_data(testing::source_path("tests/lammps/data.parity"));
  if (speed > 0) testing::randomize_motion(state.particles, speed, speed, 7);
  SimulationParams params;
  params.dt = 0.045;
  params.protocol = protocol;
  return Simulation(state.particles, state.box, params);
}

TEST(NeighborList, CandidatesHoldEveryTouchingPairUnderFastShear) {
  Simulation sim = parity_packing_under(RateControlledShear{.shear_rate = 0.05}, 0);
  expect_candidates_hold_every_touching_pair(sim, 1500);
}

TEST(NeighborList, CandidatesHoldEveryTouchingPairInAStressControlledCell) {
  StressControlled stress;
  stress.pressure = 1e-4;  // far below the packing's: the cell expands and shears
  stress.stress_ratio = 0.5;
  Simulation sim = parity_packing_under(stress, 0);
  expect_candidates_hold_every_touching_pair(sim, 1500);
}

TEST(NeighborList, CandidatesHoldEveryTouchingPairInAHotPacking) {
  Simulation sim = parity_packing_under(FixedCell{}, 0.05);
  expect_candidates_hold_every_touching_pair(sim, 1500);
}

// The candidates' margin adapts to how long selections last; it never changes a result (the
// tests above check the candidates at every step, the margin adapting as they run).
TEST(NeighborList, MarginThickensUnderFastShear) {
  Simulation sim = parity_packing_under(RateControlledShear{.shear_rate = 0.05}, 0);
  const double start = sim.neighbor_list().candidate_margin();
  EXPECT_EQ(start, NeighborList::kCandidateMarginFraction * sim.neighbor_list().skin());
  sim.run(1500);
  EXPECT_GT(sim.neighbor_list().candidate_margin(), start);
}

TEST(NeighborList, MarginThinsToItsFloorInAStillSystemByRenewedSelections) {
  // Spheres at rest on a lattice, 1.5 d apart: nothing moves, so only the renewal selects.
  const TriclinicBox box(Vec3::Zero(), 6, 6, 6, 0, 0, 0);
  Particles p;
  long label = 1;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int c = 0; c < 4; ++c) p.add(label++, 1, 0.5, kUnitDensity, 1.5 * a + 0.2, 1.5 * b + 0.2, 1.5 * c + 0.2);
  Simulation sim(p, box, SimulationParams{});
  const double skin = sim.neighbor_list().skin();
  const long selections = sim.neighbor_list().candidate_selections();
  sim.run(NeighborList::kRenewedSelection - 1);
  EXPECT_EQ(sim.neighbor_list().candidate_selections(), selections) << "renewed before its time";
  sim.run(10 * NeighborList::kRenewedSelection);
  EXPECT_EQ(sim.neighbor_list().candidate_margin(), NeighborList::kMinMarginFraction * skin);
  // Once at the floor, a still system is not reselected any more.
  const long at_floor = sim.neighbor_list().candidate_selections();
  sim.run(3 * NeighborList::kRenewedSelection);
  EXPECT_EQ(sim.neighbor_list().candidate_selections(), at_floor);
  EXPECT_EQ(sim.neighbor_list().builds(), 1);
}

}  // namespace
}  // namespace flowarrest
