// Micro-benchmarks of the engine's parts on the dense, sheared LAMMPS reference packing
// (tests/lammps/data.parity), replicated to larger N. Each reports particle-steps per second
// (items/s), the figure the LAMMPS comparison in bench/ uses.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "engine/contact_forces.h"
#include "engine/lammps_data.h"
#include "engine/testing/reference_contact_forces.h"
#include "engine/replicate.h"
#include "engine/simulation.h"

namespace flowarrest {
namespace {

// The reference packing repeated k times along each axis.
SystemState replicated_packing(int k) {
  return replicate(read_lammps_data(std::string(FLOWARREST_SOURCE_DIR) + "/tests/lammps/data.parity"), {k, k, k});
}

// The contact law alone (the pair kernel), on the touching pairs of the reference packing as
// the batched loop would see them; items are contacts.
void BM_ContactLaw(benchmark::State& state) {
  SystemState s = replicated_packing(1);
  NeighborList list(0.2);
  list.build(s.particles, s.box);
  const auto shifts = NeighborList::image_shifts(s.box);
  std::vector<ContactInput> inputs;
  std::vector<std::array<double, 3>> history;
  const Particles& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = list.begin(i); k < list.end(i); ++k) {
      const auto j = static_cast<std::size_t>(list.neighbor(k));
      const Vec3 d = Vec3(p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]) - shifts[list.image(k)];
      if (d.squaredNorm() >= (p.radius[i] + p.radius[j]) * (p.radius[i] + p.radius[j])) continue;
      inputs.push_back({d[0], d[1], d[2], d.squaredNorm(), p.radius[i], p.radius[j],
                        p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]), p.vx[i] - p.vx[j], p.vy[i] - p.vy[j],
                        p.vz[i] - p.vz[j], spin_sum(p.radius[i], 0.01, p.radius[j], 0),
                        spin_sum(p.radius[i], 0, p.radius[j], -0.01), 0});
      history.push_back({1e-3, -2e-3, 5e-4});
    }
  const ContactParams contact;
  const HookeHistoryEvaluator law(contact, 0.045, true);
  ContactOutput out{};
  for (auto _ : state) {
    for (std::size_t m = 0; m < inputs.size(); ++m) {
      std::array<double, 3> h = history[m];
      law(inputs[m], h.data(), out);
      benchmark::DoNotOptimize(out);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(inputs.size()));
}
BENCHMARK(BM_ContactLaw);

// One force call, virial tallied, on the replicated packing; items are particles.
template <class ForceCallOf>
void force_call_benchmark(benchmark::State& state, ForceCallOf&& compute) {
  SystemState s = replicated_packing(static_cast<int>(state.range(0)));
  NeighborList list(0.2);
  list.build(s.particles, s.box);
  const ContactParams contact;
  const ForceCall call{&contact, 0.045, true, Mat3::Zero()};
  ContactTally tally;
  for (auto _ : state) compute(s.particles, s.box, list, call, &tally);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}

// The batched force call (collect, law, apply over the contact candidates).
void BM_ContactForces(benchmark::State& state) {
  ContactForces forces;
  force_call_benchmark(state, [&](auto&&... args) { forces.compute(args..., TallyLevel::kVirial); });
}
BENCHMARK(BM_ContactForces)->Arg(1)->Arg(2)->Arg(4)->Arg(8);

// The plain loop kept as the oracle, for the batched loop's gain.
void BM_ReferenceContactForces(benchmark::State& state) {
  force_call_benchmark(state, [](auto&&... args) { testing::reference_contact_forces(args..., TallyLevel::kVirial); });
}
BENCHMARK(BM_ReferenceContactForces)->Arg(1)->Arg(2)->Arg(4);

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

// A stress-controlled step (the paper's protocol): integrator, barostat, rebuild check, forces.
// The packing, made at a higher pressure, decompresses towards p_a and loses contacts as it
// goes, so this shows the integrator's and the barostat's share more than the force call's.
void BM_StressStep(benchmark::State& state) {
  SystemState s = replicated_packing(static_cast<int>(state.range(0)));
  SimulationParams params;
  StressControlled stress;
  stress.pressure = 1e-4;
  stress.stress_ratio = 0.2;
  params.protocol = stress;
  Simulation sim(std::move(s.particles), s.box, params);
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * static_cast<long>(sim.particles().size()));
}
BENCHMARK(BM_StressStep)->Arg(1)->Arg(2)->Arg(4);

}  // namespace
}  // namespace flowarrest
