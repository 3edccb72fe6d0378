#include "engine/contact_forces.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/internal/contact_batch.h"
#include "engine/internal/contact_tally.h"
#include "engine/internal/cpu_clones.h"

namespace flowarrest {

namespace engine::internal {

void ContactBatch::reserve(std::size_t pairs) {
  const std::size_t n = (pairs + kLanes - 1) / kLanes;
  if (blocks.size() < n) blocks.resize(n);
}

std::size_t ContactBatch::memory_bytes() const { return blocks.capacity() * sizeof(PairBlock); }

}  // namespace engine::internal

namespace {

using engine::internal::ContactBatch;
using engine::internal::GatherRecord;
using engine::internal::ForceRecord;
using engine::internal::kLanes;
using engine::internal::PairBlock;

// A chunk's batch holds about this many candidate pairs, so that it stays in cache between
// the passes (24 numbers a pair).
constexpr int kChunk = 512;

// Prefetch::kAuto prefetches from this many particles on. Measured on a Zen 5 core (48 KiB L1,
// 1 MiB L2; alternating runs of the bench/ systems): 9 to 12% slower at N = 2000 and mixed at
// 10^4, whose data stay in the caches, and 5 to 9% faster at 10^5, whose 90 MB do not.
constexpr std::size_t kPrefetchFromParticles = 32768;

// How many candidates ahead the passes ask for the second particle's lines: about the number
// of pairs whose work covers a miss to memory (at N = 10^5, 32 beat 8, 16 and 64 by 4 to 10%
// on alternating runs once the passes were flat).
constexpr int kPrefetchAhead = 32;

// Slot s of the batch is lane s % kLanes of block s / kLanes.
inline const PairBlock& block_of(const ContactBatch& b, std::size_t s) { return b.blocks[s / kLanes]; }

// The particles [first, end) and their candidates [first_candidate, end_candidate): slot s of
// the batch holds candidate first_candidate + s.
struct Chunk {
  std::size_t first, end;
  int first_candidate, end_candidate;
  std::size_t size() const { return static_cast<std::size_t>(end_candidate - first_candidate); }
};

// Particles from first on until the chunk holds kChunk candidates: at most kChunk +
// NeighborList::max_entries() of them.
Chunk chunk_from(const NeighborList& list, std::size_t first, std::size_t n) {
  const int base = list.candidates_begin(first);
  std::size_t end = first;
  while (end < n && list.candidates_begin(end) - base < kChunk) ++end;
  return {first, end, base, list.candidates_end(end - 1)};
}

// The lattice shifts by image code, one array per component, so that a loop over lanes can
// gather from them.
struct ImageShifts {
  double x[27], y[27], z[27];
  explicit ImageShifts(const std::array<Vec3, 27>& shifts) {
    for (std::size_t k = 0; k < shifts.size(); ++k) x[k] = shifts[k][0], y[k] = shifts[k][1], z[k] = shifts[k][2];
  }
};

// One pair into lane l of block q.
template <bool kAffine>
inline void collect_pair(const GatherRecord& pi, const GatherRecord& pj, int j, double shift_x, double shift_y,
                         double shift_z, const double* __restrict history, const Mat3& L, PairBlock& q, std::size_t l) {
  const double delx = pi.x - pj.x - shift_x;
  const double dely = pi.y - pj.y - shift_y;
  const double delz = pi.z - pj.z - shift_z;
  q.j[l] = j;
  q.delx[l] = delx;
  q.dely[l] = dely;
  q.delz[l] = delz;
  q.rsq[l] = delx * delx + dely * dely + delz * delz;
  q.radi[l] = pi.radius;
  q.radj[l] = pj.radius;
  q.meff[l] = pi.mass * pj.mass / (pi.mass + pj.mass);
  double vr1 = pi.vx - pj.vx, vr2 = pi.vy - pj.vy, vr3 = pi.vz - pj.vz;
  if constexpr (kAffine) {
    vr1 += L(0, 0) * delx + L(0, 1) * dely + L(0, 2) * delz;
    vr2 += L(1, 1) * dely + L(1, 2) * delz;
    vr3 += L(2, 2) * delz;
  }
  q.vr1[l] = vr1;
  q.vr2[l] = vr2;
  q.vr3[l] = vr3;
  q.sw1[l] = spin_sum(pi.radius, pi.wx, pj.radius, pj.wx);
  q.sw2[l] = spin_sum(pi.radius, pi.wy, pj.radius, pj.wy);
  q.sw3[l] = spin_sum(pi.radius, pi.wz, pj.radius, pj.wz);
  q.s1[l] = history[0];
  q.s2[l] = history[1];
  q.s3[l] = history[2];
}

// Pass 1: each candidate pair's separation, its particles' data, its relative velocity (with
// the affine part in "full" mode) and its history into the batch. The candidates are taken in
// list order, each naming its own i: a loop per particle would end, unpredictably, after a
// handful of candidates (about 3.3 in the bench/ shear packing), and its mispredicted exits cost
// more than reading i's record again (measured: 4% at N = 2000, 6% at 10^5). One block of
// kLanes candidates at a time, one lane each, so that the loop over the lanes vectorises: its
// reads are gathers (which the compiler does as single loads), its arithmetic and its stores
// into the block are vector operations (+2.3% at N = 2000 and +1.5% at 10^5 against one
// candidate at a time, alternating in one process).
template <bool kAffine, bool kPrefetch>
FLOWARREST_CPU_CLONES void collect(const GatherRecord* __restrict records, const ImageShifts& shift,
                                   const NeighborList& list, const ForceCall& call, const Chunk& chunk,
                                   ContactBatch& b) {
  const Mat3 L = call.velocity_gradient;
  const int last_candidate = chunk.end_candidate - 1;
  const int* __restrict owners = list.candidate_owners().data();
  const int* __restrict neighbors = list.candidate_neighbors().data();
  const int* __restrict images = list.candidate_images().data();
  const double* __restrict history = list.candidate_shear(0);
  const double* __restrict sx = shift.x;
  const double* __restrict sy = shift.y;
  const double* __restrict sz = shift.z;
  const auto lane = [&](PairBlock& q, int c, int l) {
    const int j = neighbors[c], image = images[c];
    collect_pair<kAffine>(records[owners[c]], records[j], j, sx[image], sy[image], sz[image], history + 3 * c, L, q,
                          static_cast<std::size_t>(l));
  };
  const std::size_t full = chunk.size() / kLanes;
  for (std::size_t n = 0; n < full; ++n) {
    PairBlock& q = b.blocks[n];
    const int first = chunk.first_candidate + static_cast<int>(n * kLanes);
    if constexpr (kPrefetch) {
      for (int l = 0; l < static_cast<int>(kLanes); ++l) {
        const GatherRecord* ahead = records + neighbors[std::min(first + l + kPrefetchAhead, last_candidate)];
        __builtin_prefetch(ahead, 0, 3);
        __builtin_prefetch(reinterpret_cast<const char*>(ahead) + sizeof(GatherRecord) - 1, 0, 3);
      }
    }
#pragma GCC ivdep
    for (int l = 0; l < static_cast<int>(kLanes); ++l) lane(q, first + l, l);
  }
  // The last block's lanes past the chunk's last candidate repeat it: the law's values there
  // are never applied.
  if (full * kLanes < chunk.size()) {
    const int first = chunk.first_candidate + static_cast<int>(full * kLanes);
    for (int l = 0; l < static_cast<int>(kLanes); ++l) lane(b.blocks[full], std::min(first + l, last_candidate), l);
  }
}

// The records of every particle, from the columns, in one streaming pass.
FLOWARREST_CPU_CLONES void fill_records(const Particles& p, std::vector<GatherRecord>& records) {
  const std::size_t n = p.size();
  records.resize(n);
  GatherRecord* __restrict r = records.data();
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = {p.x[i], p.y[i], p.z[i], p.radius[i], p.mass[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i], 0.0};
  }
}

// The summed forces and torques into the particles' columns.
FLOWARREST_CPU_CLONES void copy_forces(const std::vector<ForceRecord>& forces, Particles& p) {
  const ForceRecord* __restrict f = forces.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  double* __restrict tx = p.tx.data();
  double* __restrict ty = p.ty.data();
  double* __restrict tz = p.tz.data();
  for (std::size_t i = 0; i < forces.size(); ++i) {
    fx[i] = f[i].fx, fy[i] = f[i].fy, fz[i] = f[i].fz;
    tx[i] = f[i].tx, ty[i] = f[i].ty, tz[i] = f[i].tz;
  }
}

// Pass 2: the contact law on every candidate pair, results into the batch; a pair that does not
// touch gets no force and loses its history. Contiguous arrays in and out and a branch-free
// law: the loop vectorises. (The law's value for a pair apart, even a NaN, is discarded.)
FLOWARREST_CPU_CLONES void evaluate(const ForceCall& call, ContactBatch& b, std::size_t count) {
  const HookeHistoryEvaluator contact(*call.params, call.dt, call.update_history);
  const std::size_t blocks = (count + kLanes - 1) / kLanes;
  for (std::size_t n = 0; n < blocks; ++n) {
    PairBlock& q = b.blocks[n];
    // The lanes of a block are independent: one vector operation each (fewer lanes per
    // operation on narrower machines). The unused lanes of the last block are computed too.
#pragma GCC ivdep
    for (std::size_t l = 0; l < kLanes; ++l) {
      const ContactInput c{q.delx[l], q.dely[l], q.delz[l], q.rsq[l], q.radi[l], q.radj[l], q.meff[l],     q.vr1[l],
                           q.vr2[l],  q.vr3[l],  q.sw1[l],  q.sw2[l], q.sw3[l]};
      double shear[3] = {q.s1[l], q.s2[l], q.s3[l]};
      ContactOutput out;
      contact(c, shear, out);
      const double radsum = q.radi[l] + q.radj[l];
      const bool touches = q.rsq[l] < radsum * radsum;
      q.s1[l] = touches ? shear[0] : 0.0;
      q.s2[l] = touches ? shear[1] : 0.0;
      q.s3[l] = touches ? shear[2] : 0.0;
      q.fx[l] = touches ? out.fx : 0.0;
      q.fy[l] = touches ? out.fy : 0.0;
      q.fz[l] = touches ? out.fz : 0.0;
      q.tor1[l] = touches ? out.tor1 : 0.0;
      q.tor2[l] = touches ? out.tor2 : 0.0;
      q.tor3[l] = touches ? out.tor3 : 0.0;
      q.ccel[l] = touches ? out.ccel : 0.0;
    }
  }
}

struct VirialSums {
  double xx = 0, xy = 0, xz = 0, yx = 0, yy = 0, yz = 0, zx = 0, zy = 0, zz = 0;
  void add(double fx, double fy, double fz, double dx, double dy, double dz) {
    xx += fx * dx, xy += fx * dy, xz += fx * dz;
    yx += fy * dx, yy += fy * dy, yz += fy * dz;
    zx += fz * dx, zy += fz * dy, zz += fz * dz;
  }
  Mat3 matrix() const {
    Mat3 m;
    m << xx, xy, xz, yx, yy, yz, zx, zy, zz;
    return m;
  }
};

// Pass 3: forces and torques onto the particles and the history back into the list, in list
// order; the tally to its level. A pair apart adds zeros, which leave every sum as it is.
// Flat over the candidates, like the collect pass; each pair adds to both its particles in
// turn, as in LAMMPS's loop.
template <TallyLevel kLevel, bool kPrefetch>
FLOWARREST_CPU_CLONES void apply(ForceRecord* forces, NeighborList& list, const ForceCall& call, const Chunk& chunk,
                                 const ContactBatch& b, VirialSums& virial, ContactTally* tally) {
  ForceRecord* __restrict force = forces;
  for (int c = chunk.first_candidate; c < chunk.end_candidate; ++c) {
    const std::size_t s = static_cast<std::size_t>(c - chunk.first_candidate);
    const PairBlock& q = block_of(b, s);
    const std::size_t l = s % kLanes;
    if constexpr (kPrefetch) {
      const std::size_t ahead = std::min(s + kPrefetchAhead, chunk.size() - 1);
      __builtin_prefetch(force + block_of(b, ahead).j[ahead % kLanes], 1, 3);
    }
    const int i = list.candidate_owner(c);
    const int j = q.j[l];
    const double radi = q.radi[l], radj = q.radj[l];
    const double pfx = q.fx[l], pfy = q.fy[l], pfz = q.fz[l];
    const double tor1 = q.tor1[l], tor2 = q.tor2[l], tor3 = q.tor3[l];
    ForceRecord& fi = force[i];
    fi.fx += pfx;
    fi.fy += pfy;
    fi.fz += pfz;
    fi.tx -= radi * tor1;
    fi.ty -= radi * tor2;
    fi.tz -= radi * tor3;
    ForceRecord& fj = force[j];
    fj.fx -= pfx;
    fj.fy -= pfy;
    fj.fz -= pfz;
    fj.tx -= radj * tor1;
    fj.ty -= radj * tor2;
    fj.tz -= radj * tor3;
    double* shear = list.candidate_shear(c);
    shear[0] = q.s1[l];
    shear[1] = q.s2[l];
    shear[2] = q.s3[l];
    if constexpr (kLevel != TallyLevel::kNone) virial.add(pfx, pfy, pfz, q.delx[l], q.dely[l], q.delz[l]);
    if constexpr (kLevel == TallyLevel::kFull) {
      if (q.rsq[l] < (radi + radj) * (radi + radj)) {
        ContactInput in{};
        in.delx = q.delx[l];
        in.dely = q.dely[l];
        in.delz = q.delz[l];
        in.rsq = q.rsq[l];
        in.radi = radi;
        in.radj = radj;
        const ContactOutput out{pfx, pfy, pfz, tor1, tor2, tor3, q.ccel[l]};
        engine::internal::tally_observables(in, out, shear, *call.params, *tally);
      }
    }
  }
}

template <TallyLevel kLevel, bool kPrefetch>
void compute_in_chunks(std::size_t n, const GatherRecord* records, ForceRecord* forces, const TriclinicBox& box,
                       NeighborList& list, const ForceCall& call, ContactBatch& batch, ContactTally* tally) {
  const ImageShifts shifts(NeighborList::image_shifts(box));
  const bool affine = call.params->contact_velocity == ContactVelocity::kFull && call.velocity_gradient != Mat3::Zero();
  batch.reserve(kChunk + static_cast<std::size_t>(list.max_entries()));
  VirialSums virial;
  for (std::size_t next = 0; next < n;) {
    const Chunk chunk = chunk_from(list, next, n);
    affine ? collect<true, kPrefetch>(records, shifts, list, call, chunk, batch)
           : collect<false, kPrefetch>(records, shifts, list, call, chunk, batch);
    evaluate(call, batch, chunk.size());
    apply<kLevel, kPrefetch>(forces, list, call, chunk, batch, virial, tally);
    next = chunk.end;
  }
  if constexpr (kLevel != TallyLevel::kNone) tally->virial = virial.matrix();
}

template <bool kPrefetch>
void compute_at_level(std::size_t n, const GatherRecord* records, ForceRecord* forces, const TriclinicBox& box,
                      NeighborList& list, const ForceCall& call, ContactBatch& batch, ContactTally* tally,
                      TallyLevel level) {
  switch (level) {
    case TallyLevel::kNone:
      return compute_in_chunks<TallyLevel::kNone, kPrefetch>(n, records, forces, box, list, call, batch, tally);
    case TallyLevel::kVirial:
      return compute_in_chunks<TallyLevel::kVirial, kPrefetch>(n, records, forces, box, list, call, batch, tally);
    case TallyLevel::kFull:
      return compute_in_chunks<TallyLevel::kFull, kPrefetch>(n, records, forces, box, list, call, batch, tally);
  }
}

}  // namespace

ContactForces::ContactForces(Prefetch prefetch)
    : state_(std::make_unique<engine::internal::ContactForcesState>()), prefetch_(prefetch) {}
ContactForces::~ContactForces() = default;
ContactForces::ContactForces(ContactForces&&) noexcept = default;
ContactForces& ContactForces::operator=(ContactForces&&) noexcept = default;

const engine::internal::ForceRecord* ContactForces::force_records() const { return state_->force_records.data(); }

void ContactForces::compute(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                            ContactTally* tally, TallyLevel level) {
  compute_records(p, box, list, call, tally, level);
  store_forces(p);
}

void ContactForces::compute_records(const Particles& p, const TriclinicBox& box, NeighborList& list,
                                    const ForceCall& call, ContactTally* tally, TallyLevel level) {
  if (!tally) level = TallyLevel::kNone;
  if (tally) *tally = ContactTally{};
  const bool prefetch =
      prefetch_ == Prefetch::kAlways || (prefetch_ == Prefetch::kAuto && p.size() >= kPrefetchFromParticles);
  engine::internal::ContactForcesState& s = *state_;
  fill_records(p, s.records);
  s.force_records.assign(p.size(), ForceRecord{});
  prefetch ? compute_at_level<true>(p.size(), s.records.data(), s.force_records.data(), box, list, call, s.batch, tally, level)
           : compute_at_level<false>(p.size(), s.records.data(), s.force_records.data(), box, list, call, s.batch, tally, level);
}

void ContactForces::store_forces(Particles& p) const { copy_forces(state_->force_records, p); }

void ContactForces::load_forces(const Particles& p) {
  state_->force_records.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    state_->force_records[i] = {p.fx[i], p.fy[i], p.fz[i], p.tx[i], p.ty[i], p.tz[i]};
  }
}

std::size_t ContactForces::memory_bytes() const {
  return state_->batch.memory_bytes() + state_->records.capacity() * sizeof(GatherRecord) +
         state_->force_records.capacity() * sizeof(ForceRecord);
}

void compute_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                            ContactTally* tally, TallyLevel level) {
  ContactForces forces;
  forces.compute(p, box, list, call, tally, level);
}

}  // namespace flowarrest
