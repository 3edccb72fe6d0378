#pragma once
// The plain pair loop: the contact law applied to each listed pair in turn, forces added as
// they come, exactly as LAMMPS pair gran/hooke/history does. It is the correctness oracle for
// the batched loop of contact_forces.h (OpenMM's reference-platform idea), used by the tests;
// the engine itself runs the batched one.
#include "engine/contact_forces.h"

namespace flowarrest::testing {

void reference_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                              ContactTally* tally, TallyLevel level = TallyLevel::kFull);

}  // namespace flowarrest::testing
