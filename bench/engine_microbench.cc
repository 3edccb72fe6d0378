// Micro-benchmarks of the engine's parts on the dense, sheared LAMMPS reference packing
// (tests/lammps/data.parity), replicated to larger N. Each reports particle-steps per second
// (items/s), the figure the LAMMPS comparison in bench/ uses.
#include <benchmark/benchmark.h>

#include "engine/contact_forces.h"
#include "engine/lammps_data.h"
#include "engine/simulation.h"

namespace flowarrest {
namespace {

// The reference packing repeated k times along each axis.
SystemState replicated_packing(int k) {
  const SystemState base = read_lammps_data(std::string(FLOWARREST_SOURCE_DIR) + "/tests/lammps/data.parity");
  const TriclinicBox& b = base.box;
  SystemState out{Particles{}, TriclinicBox(b.lo(), k * b.lx(), k * b.ly(), k * b.lz(), k * b.xy(), k * b.xz(), k * b.yz())};
  long id = 1;
  for (int a = 0; a < k; ++a)
    for (int c = 0; c < k; ++c)
      for (int d = 0; d < k; ++d) {
        const Vec3 shift = b.lattice_vector(a, c, d);
        const Particles& p = base.particles;
        for (std::size_t i = 0; i < p.size(); ++i) {
          out.particles.add(id++, 1, p.radius[i], kUnitDensity, p.x[i] + shift[0], p.y[i] + shift[1], p.z[i] + shift[2]);
          out.particles.vx.back() = p.vx[i];
          out.particles.vy.back() = p.vy[i];
          out.particles.vz.back() = p.vz[i];
        }
      }
  return out;
}

void BM_ContactForces(benchmark::State& state) {
  SystemState s = replicated_packing(static_cast<int>(state.range(0)));
  NeighborList list(0.2);
  list.build(s.particles, s.box);
  const ContactParams contact;
  const ForceCall call{&contact, 0.045, true, Mat3::Zero()};
  for (auto _ : state) compute_contact_forces(s.particles, s.box, list, call, nullptr);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}
BENCHMARK(BM_ContactForces)->Arg(1)->Arg(2)->Arg(4);

void BM_NeighborBuild(benchmark::State& state) {
  SystemState s = replicated_packing(static_cast<int>(state.range(0)));
  NeighborList list(0.2);
  for (auto _ : state) list.build(s.particles, s.box);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}
BENCHMARK(BM_NeighborBuild)->Arg(1)->Arg(2)->Arg(4);

void BM_ShearStep(benchmark::State& state) {
  SystemState s = replicated_packing(static_cast<int>(state.range(0)));
  SimulationParams params;
  params.protocol = RateControlledShear{1e-3};
  Simulation sim(std::move(s.particles), s.box, params);
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * static_cast<long>(sim.particles().size()));
}
BENCHMARK(BM_ShearStep)->Arg(1)->Arg(2)->Arg(4);

}  // namespace
}  // namespace flowarrest
