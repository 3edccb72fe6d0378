#pragma once
// The neighbour-list loop that applies the contact law to every listed pair that touches, in
// three passes over a cache-sized batch of the list's contact candidates (the only pairs that
// can touch): collect each pair's separation and its particles' data, evaluate the contact
// law on all of them in a loop with no branches, gathers or stores into the particles, so
// that it vectorises (a pair found apart gets no force and loses its history), then add the
// forces to the particles and write the history back, in list order.
#include <vector>

#include "engine/box.h"
#include "engine/contact_law.h"
#include "engine/neighbor_list.h"
#include "engine/particles.h"
#include "engine/vec3.h"

namespace flowarrest {

// Sums over the touching pairs of one force evaluation, for observables.
struct ContactTally {
  Mat3 virial = Mat3::Zero();   // sum over contacts of f_ij (x) (x_i - x_j), not symmetrized
  Mat3 normals = Mat3::Zero();  // sum of n n over contacts with non-zero normal force
  long contacts = 0;            // pairs with non-zero normal force
  long overlaps = 0;            // pairs that overlap at all
  long sliding = 0;             // contacts at the Coulomb cap
  double potential_energy = 0;  // 1/2 k_n delta^2 + 1/2 k_t |s|^2 over overlapping pairs
};

// How much a force call sums besides forces: nothing, the virial alone (what a barostat needs
// every step), or every observable.
enum class TallyLevel { kNone, kVirial, kFull };

struct ForceCall {
  const ContactParams* params;
  double dt;
  bool update_history;
  // Velocity gradient of the cell, Hdot H^-1; its action on x_i - x_j is added to the
  // relative velocity in "full" contact-velocity mode.
  Mat3 velocity_gradient = Mat3::Zero();
};

namespace internal {
// Pairs go in blocks of kLanes, each field of a block contiguous: one vector register per
// field for the contact law, and one base address per block for the passes that fill and read
// it.
inline constexpr std::size_t kLanes = 8;

struct alignas(64) PairBlock {
  double delx[kLanes], dely[kLanes], delz[kLanes], rsq[kLanes];
  // The pair's particles, copied so that the contact law reads only this block.
  double radi[kLanes], radj[kLanes], meff[kLanes];
  double vr1[kLanes], vr2[kLanes], vr3[kLanes];
  double sw1[kLanes], sw2[kLanes], sw3[kLanes];  // r_i w_i + r_j w_j
  double s1[kLanes], s2[kLanes], s3[kLanes];  // contact history: in, then updated
  double fx[kLanes], fy[kLanes], fz[kLanes], tor1[kLanes], tor2[kLanes], tor3[kLanes], ccel[kLanes];
  int j[kLanes];  // the pair's second particle
};

// What the collect pass reads of a particle, in one record: a pair's second particle costs two
// cache lines instead of one line in each of eleven arrays. 96 bytes, 32-aligned, so every
// record lies across exactly two lines.
struct alignas(32) GatherRecord {
  double x, y, z, radius, mass, vx, vy, vz, wx, wy, wz, unused;
};

// A particle's summed force and torque, one cache line: the apply pass's scatter to a pair's
// second particle touches one line instead of one in each of six arrays.
struct alignas(64) ForceRecord {
  double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
};

// A chunk of the candidate pairs of one force call; kept between calls so that the step loop
// does not allocate, and small, so that it stays in cache.
struct ContactBatch {
  std::vector<PairBlock> blocks;
  void reserve(std::size_t pairs);  // grows only
  std::size_t memory_bytes() const;
};
}  // namespace internal

// Whether the collect and apply passes ask the cache, some pairs ahead, for the lines of each
// pair's second particle. It changes no result, only speed: in a system larger than the
// caches it hides the latency of those scattered reads, in a smaller one it costs
// instructions for lines that are already there (kAuto decides by the particle count).
enum class Prefetch { kAuto, kAlways, kNever };

class ContactForces {
 public:
  explicit ContactForces(Prefetch prefetch = Prefetch::kAuto) : prefetch_(prefetch) {}
  // Zeroes and recomputes forces and torques, and resets and fills *tally to the given level.
  void compute(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
               ContactTally* tally, TallyLevel level = TallyLevel::kFull);
  // The same forces and torques, left in force_records() and not stored into the particles'
  // columns: a step's kicks read them there, one record a particle instead of six columns,
  // and the columns are filled only when someone looks (store_forces).
  void compute_records(const Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                       ContactTally* tally, TallyLevel level);
  const std::vector<internal::ForceRecord>& force_records() const { return force_records_; }
  void store_forces(Particles& p) const;  // force_records() into the columns
  void load_forces(const Particles& p);   // the columns into force_records() (a restored state)
  std::size_t memory_bytes() const;

 private:
  internal::ContactBatch batch_;
  std::vector<internal::GatherRecord> records_;  // the particles' records, refilled every call
  std::vector<internal::ForceRecord> force_records_;  // the last call's forces and torques
  Prefetch prefetch_;
};

// One call of a fresh ContactForces (allocates its batch).
void compute_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list,
                            const ForceCall& call, ContactTally* tally,
                            TallyLevel level = TallyLevel::kFull);

}  // namespace flowarrest
