#include "engine/contact_forces.h"

#include <algorithm>
#include <cmath>

#include "engine/internal/contact_tally.h"
#include "engine/internal/cpu_clones.h"

namespace flowarrest {

namespace internal {

namespace {

// Every column of the batch, const or not, to f.
template <class Batch, class F>
void for_each_column(Batch& b, const F& f) {
  for (auto* v : {&b.entry, &b.i, &b.j}) f(*v);
  for (auto* v : {&b.delx, &b.dely, &b.delz, &b.rsq, &b.radi, &b.radj, &b.massi, &b.massj, &b.vr1, &b.vr2, &b.vr3, &b.wi1, &b.wi2,
                  &b.wi3, &b.wj1, &b.wj2, &b.wj3, &b.s1, &b.s2, &b.s3, &b.fx, &b.fy, &b.fz, &b.tor1, &b.tor2, &b.tor3,
                  &b.ccel}) {
    f(*v);
  }
}

}  // namespace

void ContactBatch::reserve(std::size_t pairs) {
  // One slot more than the pairs: the select pass writes a slot before knowing whether it keeps it.
  const std::size_t n = pairs + 1;
  if (entry.size() >= n) return;
  for_each_column(*this, [n](auto& column) { column.resize(n); });
}

std::size_t ContactBatch::memory_bytes() const {
  std::size_t bytes = 0;
  for_each_column(*this, [&bytes](const auto& column) { bytes += column.capacity() * sizeof(column[0]); });
  return bytes;
}

}  // namespace internal

namespace {

using internal::ContactBatch;

// The batch holds about this many touching pairs at a time, so that it stays in cache between
// the passes (30 numbers a pair).
constexpr std::size_t kChunk = 512;

// Pass 1: the separations of the candidate pairs of particles first, first + 1, ... until the
// batch holds kChunk touching pairs or the particles run out; the touching ones go to the
// batch (no other listed pair can touch). Returns the next particle; count is set to the number of touching pairs. The batch
// must hold kChunk + NeighborList::max_entries() pairs.
FLOWARREST_CPU_CLONES std::size_t select_touching(const Particles& p, const std::array<Vec3, 27>& shifts, const NeighborList& list,
                            ContactBatch& b, std::size_t first, std::size_t& count) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict rad = p.radius.data();
  std::size_t m = 0;
  const std::size_t n = p.size();
  std::size_t i = first;
  for (; i < n && m < kChunk; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], radi = rad[i];
    const int end = list.candidates_end(i);
    for (int c = list.candidates_begin(i); c < end; ++c) {
      const int k = list.candidate(c);
      const int j = list.neighbor(k);
      const Vec3& shift = shifts[list.image(k)];
      const double delx = xi - x[j] - shift[0];
      const double dely = yi - y[j] - shift[1];
      const double delz = zi - z[j] - shift[2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radsum = radi + rad[j];
      b.entry[m] = k;
      b.i[m] = static_cast<int>(i);
      b.j[m] = j;
      b.delx[m] = delx;
      b.dely[m] = dely;
      b.delz[m] = delz;
      b.rsq[m] = rsq;
      m += rsq < radsum * radsum;
    }
  }
  count = m;
  return i;
}

// Pass 2: the touching pairs' particle data and history into the batch, the relative
// velocity with the affine part in "full" mode.
template <bool kAffine>
FLOWARREST_CPU_CLONES void gather(const Particles& p, const NeighborList& list, const ForceCall& call, ContactBatch& b, std::size_t count) {
  const Mat3& L = call.velocity_gradient;
  const double l00 = L(0, 0), l01 = L(0, 1), l02 = L(0, 2), l11 = L(1, 1), l12 = L(1, 2), l22 = L(2, 2);
  for (std::size_t m = 0; m < count; ++m) {
    const int i = b.i[m], j = b.j[m];
    b.radi[m] = p.radius[i];
    b.radj[m] = p.radius[j];
    b.massi[m] = p.mass[i];
    b.massj[m] = p.mass[j];
    double vr1 = p.vx[i] - p.vx[j], vr2 = p.vy[i] - p.vy[j], vr3 = p.vz[i] - p.vz[j];
    if constexpr (kAffine) {
      vr1 += l00 * b.delx[m] + l01 * b.dely[m] + l02 * b.delz[m];
      vr2 += l11 * b.dely[m] + l12 * b.delz[m];
      vr3 += l22 * b.delz[m];
    }
    b.vr1[m] = vr1;
    b.vr2[m] = vr2;
    b.vr3[m] = vr3;
    b.wi1[m] = p.wx[i];
    b.wi2[m] = p.wy[i];
    b.wi3[m] = p.wz[i];
    b.wj1[m] = p.wx[j];
    b.wj2[m] = p.wy[j];
    b.wj3[m] = p.wz[j];
    const double* shear = list.shear(b.entry[m]);
    b.s1[m] = shear[0];
    b.s2[m] = shear[1];
    b.s3[m] = shear[2];
  }
}

// Pass 3: the contact law on each touching pair, results into the batch. Contiguous arrays in
// and out and a branch-free law: the loop vectorises.
FLOWARREST_CPU_CLONES void evaluate(const ForceCall& call, ContactBatch& b, std::size_t count) {
  const HookeHistoryEvaluator contact(*call.params, call.dt, call.update_history);
  const double* __restrict delx = b.delx.data();
  const double* __restrict dely = b.dely.data();
  const double* __restrict delz = b.delz.data();
  const double* __restrict rsq = b.rsq.data();
  const double* __restrict radi = b.radi.data();
  const double* __restrict radj = b.radj.data();
  const double* __restrict massi = b.massi.data();
  const double* __restrict massj = b.massj.data();
  const double* __restrict vr1 = b.vr1.data();
  const double* __restrict vr2 = b.vr2.data();
  const double* __restrict vr3 = b.vr3.data();
  const double* __restrict wi1 = b.wi1.data();
  const double* __restrict wi2 = b.wi2.data();
  const double* __restrict wi3 = b.wi3.data();
  const double* __restrict wj1 = b.wj1.data();
  const double* __restrict wj2 = b.wj2.data();
  const double* __restrict wj3 = b.wj3.data();
  double* __restrict s1 = b.s1.data();
  double* __restrict s2 = b.s2.data();
  double* __restrict s3 = b.s3.data();
  double* __restrict fx = b.fx.data();
  double* __restrict fy = b.fy.data();
  double* __restrict fz = b.fz.data();
  double* __restrict tor1 = b.tor1.data();
  double* __restrict tor2 = b.tor2.data();
  double* __restrict tor3 = b.tor3.data();
  double* __restrict ccel = b.ccel.data();
  // The batch's arrays are distinct vectors; GCC does not take __restrict on locals as proof.
#pragma GCC ivdep
  for (std::size_t m = 0; m < count; ++m) {
    // The effective mass here rather than in the gather: its division vectorises here.
    const double meff = massi[m] * massj[m] / (massi[m] + massj[m]);
    const ContactInput c{delx[m], dely[m], delz[m], rsq[m], radi[m], radj[m], meff,   vr1[m], vr2[m], vr3[m],
                         wi1[m],  wi2[m],  wi3[m],  wj1[m], wj2[m],  wj3[m]};
    double shear[3] = {s1[m], s2[m], s3[m]};
    ContactOutput out;
    contact(c, shear, out);
    s1[m] = shear[0];
    s2[m] = shear[1];
    s3[m] = shear[2];
    fx[m] = out.fx;
    fy[m] = out.fy;
    fz[m] = out.fz;
    tor1[m] = out.tor1;
    tor2[m] = out.tor2;
    tor3[m] = out.tor3;
    ccel[m] = out.ccel;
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

// Pass 4: forces and torques onto the particles and the history back into the list, in list
// order, where every candidate of the chunk's [first_candidate, end_candidate) that does not
// touch loses its history (the other entries' history is zero already); the tally to its
// level. Particle i's share of its pairs is summed before it is added, so the sums associate
// differently from LAMMPS's loop (rounding only).
template <TallyLevel kLevel>
FLOWARREST_CPU_CLONES void apply(Particles& p, NeighborList& list, const ForceCall& call, const ContactBatch& b, std::size_t count,
           int first_candidate, int end_candidate, VirialSums& virial, ContactTally* tally) {
  // The touching entries are a subsequence of the candidates.
  int candidate = first_candidate;
  auto clear_until = [&](int k) {
    for (; candidate < end_candidate && list.candidate(candidate) != k; ++candidate) {
      std::fill_n(list.shear(list.candidate(candidate)), 3, 0.0);
    }
  };
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  double* __restrict tx = p.tx.data();
  double* __restrict ty = p.ty.data();
  double* __restrict tz = p.tz.data();
  const double* __restrict rad = p.radius.data();
  // The batch runs through i in order: i's sums stay in registers until i changes.
  int owner = count > 0 ? b.i[0] : 0;
  double ofx = 0, ofy = 0, ofz = 0, otx = 0, oty = 0, otz = 0;
  auto flush = [&] {
    fx[owner] += ofx, fy[owner] += ofy, fz[owner] += ofz;
    tx[owner] += otx, ty[owner] += oty, tz[owner] += otz;
    ofx = ofy = ofz = otx = oty = otz = 0;
  };
  for (std::size_t m = 0; m < count; ++m) {
    const int i = b.i[m], j = b.j[m];
    const double radi = rad[i], radj = rad[j];
    if (i != owner) {
      flush();
      owner = i;
    }
    ofx += b.fx[m];
    ofy += b.fy[m];
    ofz += b.fz[m];
    otx -= radi * b.tor1[m];
    oty -= radi * b.tor2[m];
    otz -= radi * b.tor3[m];
    fx[j] -= b.fx[m];
    fy[j] -= b.fy[m];
    fz[j] -= b.fz[m];
    tx[j] -= radj * b.tor1[m];
    ty[j] -= radj * b.tor2[m];
    tz[j] -= radj * b.tor3[m];
    clear_until(b.entry[m]);
    ++candidate;
    double* shear = list.shear(b.entry[m]);
    shear[0] = b.s1[m];
    shear[1] = b.s2[m];
    shear[2] = b.s3[m];
    if constexpr (kLevel != TallyLevel::kNone) virial.add(b.fx[m], b.fy[m], b.fz[m], b.delx[m], b.dely[m], b.delz[m]);
    if constexpr (kLevel == TallyLevel::kFull) {
      ContactInput c{};
      c.delx = b.delx[m];
      c.dely = b.dely[m];
      c.delz = b.delz[m];
      c.rsq = b.rsq[m];
      c.radi = radi;
      c.radj = radj;
      const ContactOutput out{b.fx[m], b.fy[m], b.fz[m], b.tor1[m], b.tor2[m], b.tor3[m], b.ccel[m]};
      internal::tally_observables(c, out, shear, *call.params, *tally);
    }
  }
  if (count > 0) flush();
  clear_until(-1);  // no entry is -1: clears the rest
}


template <TallyLevel kLevel>
void compute_in_chunks(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                       ContactBatch& batch, ContactTally* tally) {
  const auto shifts = NeighborList::image_shifts(box);
  const bool affine = call.params->contact_velocity == ContactVelocity::kFull && call.velocity_gradient != Mat3::Zero();
  batch.reserve(kChunk + static_cast<std::size_t>(list.max_entries()));
  VirialSums virial;
  for (std::size_t next = 0; next < p.size();) {
    std::size_t count = 0;
    const std::size_t first = next;
    next = select_touching(p, shifts, list, batch, first, count);
    affine ? gather<true>(p, list, call, batch, count) : gather<false>(p, list, call, batch, count);
    evaluate(call, batch, count);
    apply<kLevel>(p, list, call, batch, count, list.candidates_begin(first), list.candidates_end(next - 1), virial,
                  tally);
  }
  if constexpr (kLevel != TallyLevel::kNone) tally->virial = virial.matrix();
}

}  // namespace

void ContactForces::compute(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                            ContactTally* tally, TallyLevel level) {
  p.zero_forces();
  if (!tally) level = TallyLevel::kNone;
  if (tally) *tally = ContactTally{};
  switch (level) {
    case TallyLevel::kNone:
      return compute_in_chunks<TallyLevel::kNone>(p, box, list, call, batch_, tally);
    case TallyLevel::kVirial:
      return compute_in_chunks<TallyLevel::kVirial>(p, box, list, call, batch_, tally);
    case TallyLevel::kFull:
      return compute_in_chunks<TallyLevel::kFull>(p, box, list, call, batch_, tally);
  }
}

void compute_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                            ContactTally* tally, TallyLevel level) {
  ContactForces forces;
  forces.compute(p, box, list, call, tally, level);
}

}  // namespace flowarrest
