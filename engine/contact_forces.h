#pragma once
// The neighbour-list loop that applies the contact law to every listed pair, in passes over a
// batch of touching pairs: select the pairs that touch (branch-free), gather their particles'
// data, evaluate the contact law on them in a loop with no branches, gathers or stores into
// the particles, so that it vectorises, then add the forces to the particles in list order.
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
// A chunk of the touching pairs of one force call, structure of arrays; kept between calls so
// that the step loop does not allocate, and small, so that it stays in cache.
struct ContactBatch {
  std::vector<int> entry, i, j;  // list entry and its pair
  std::vector<double> delx, dely, delz, rsq;
  // The pair's particles, gathered so that the contact loop reads only contiguous arrays.
  std::vector<double> radi, radj, massi, massj, vr1, vr2, vr3, wi1, wi2, wi3, wj1, wj2, wj3;
  std::vector<double> s1, s2, s3;  // contact history: in, then updated
  std::vector<double> fx, fy, fz, tor1, tor2, tor3, ccel;
  void reserve(std::size_t pairs);  // grows only
  std::size_t memory_bytes() const;
};
}  // namespace internal

class ContactForces {
 public:
  // Zeroes and recomputes forces and torques, and resets and fills *tally to the given level.
  void compute(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
               ContactTally* tally, TallyLevel level = TallyLevel::kFull);
  std::size_t memory_bytes() const { return batch_.memory_bytes(); }

 private:
  internal::ContactBatch batch_;
};

// One call of a fresh ContactForces (allocates its batch).
void compute_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list,
                            const ForceCall& call, ContactTally* tally,
                            TallyLevel level = TallyLevel::kFull);

}  // namespace flowarrest
