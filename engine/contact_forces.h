#pragma once
// The neighbour-list loop that applies the contact law to every listed pair.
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

// Zeroes and recomputes forces and torques, and resets and fills *tally to the given level.
void compute_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list,
                            const ForceCall& call, ContactTally* tally,
                            TallyLevel level = TallyLevel::kFull);

}  // namespace flowarrest
