#pragma once
// The neighbour-list loop that applies the contact law to every listed pair that touches, in
// three passes over a cache-sized batch of the list's contact candidates (the only pairs that
// can touch): collect each pair's separation and its particles' data, evaluate the contact
// law on all of them in a loop with no branches, gathers or stores into the particles, so
// that it vectorises (a pair found apart gets no force and loses its history), then add the
// forces to the particles and write the history back, in list order.
#include <memory>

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

namespace engine::internal {
struct ContactForcesState;  // engine/internal/contact_batch.h
struct ForceRecord;
}  // namespace engine::internal

// Whether the collect and apply passes ask the cache, some pairs ahead, for the lines of each
// pair's second particle. It changes no result, only speed: in a system larger than the
// caches it hides the latency of those scattered reads, in a smaller one it costs
// instructions for lines that are already there (kAuto decides by the particle count).
enum class Prefetch { kAuto, kAlways, kNever };

class ContactForces {
 public:
  explicit ContactForces(Prefetch prefetch = Prefetch::kAuto);
  ~ContactForces();
  ContactForces(ContactForces&&) noexcept;
  ContactForces& operator=(ContactForces&&) noexcept;
  // Zeroes and recomputes forces and torques, and resets and fills *tally to the given level.
  void compute(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
               ContactTally* tally, TallyLevel level = TallyLevel::kFull);
  // The same forces and torques, left in force_records() and not stored into the particles'
  // columns: a step's kicks read them there, one record a particle instead of six columns,
  // and the columns are filled only when someone looks (store_forces).
  void compute_records(const Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                       ContactTally* tally, TallyLevel level);
  // One record a particle, in particle order (engine/internal/contact_batch.h).
  const engine::internal::ForceRecord* force_records() const;
  void store_forces(Particles& p) const;  // force_records() into the columns
  void load_forces(const Particles& p);   // the columns into force_records() (a restored state)
  std::size_t memory_bytes() const;

 private:
  // The batch, the particles' records and the last call's forces: implementation, kept out of
  // this header.
  std::unique_ptr<engine::internal::ContactForcesState> state_;
  Prefetch prefetch_;
};

// One call of a fresh ContactForces (allocates its batch).
void compute_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list,
                            const ForceCall& call, ContactTally* tally,
                            TallyLevel level = TallyLevel::kFull);

}  // namespace flowarrest
