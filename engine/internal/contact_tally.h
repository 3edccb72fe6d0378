#pragma once
// The observables a full force call sums over the overlapping pairs besides the virial
// (TallyLevel::kFull), shared by the batched and the reference pair loops.
#include <cmath>

#include "engine/contact_forces.h"

namespace flowarrest::engine::internal {

inline void tally_observables(const ContactInput& c, const ContactOutput& out, const double* shear,
                              const ContactParams& params, ContactTally& tally) {
  ++tally.overlaps;
  const double r = std::sqrt(c.rsq);
  const double delta = c.radi + c.radj - r;
  tally.potential_energy += 0.5 * params.k_n * delta * delta +
                            0.5 * params.k_t * (shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]);
  if (out.ccel == 0.0) return;
  ++tally.contacts;
  const Vec3 d(c.delx, c.dely, c.delz);
  const Vec3 f(out.fx, out.fy, out.fz);
  const Vec3 nrm = d / r;
  tally.normals += nrm * nrm.transpose();
  const double fn = std::fabs(out.ccel * r);
  const Vec3 ft = f - out.ccel * d;
  if (params.mu_s > 0 && ft.norm() >= params.mu_s * fn * (1 - 1e-12)) ++tally.sliding;
}

}  // namespace flowarrest::engine::internal
