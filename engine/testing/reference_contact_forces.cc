#include "engine/testing/reference_contact_forces.h"

#include <cmath>

#include "engine/internal/contact_tally.h"

namespace flowarrest::testing {

namespace {

template <TallyLevel kLevel, bool kAffine>
void pair_loop(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
               ContactTally* tally) {
  const HookeHistoryEvaluator contact(*call.params, call.dt, call.update_history);
  const auto shifts = NeighborList::image_shifts(box);
  const Mat3& L = call.velocity_gradient;
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* z = p.z.data();
  const double* vx = p.vx.data();
  const double* vy = p.vy.data();
  const double* vz = p.vz.data();
  const double* wx = p.wx.data();
  const double* wy = p.wy.data();
  const double* wz = p.wz.data();
  const double* rad = p.radius.data();
  const double* mass = p.mass.data();
  double* fx = p.fx.data();
  double* fy = p.fy.data();
  double* fz = p.fz.data();
  double* tx = p.tx.data();
  double* ty = p.ty.data();
  double* tz = p.tz.data();
  const std::size_t n = p.size();
  ContactInput c;
  ContactOutput out;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = list.begin(i); k < list.end(i); ++k) {
      const int j = list.neighbor(k);
      const Vec3& shift = shifts[list.image(k)];
      c.delx = x[i] - x[j] - shift[0];
      c.dely = y[i] - y[j] - shift[1];
      c.delz = z[i] - z[j] - shift[2];
      c.rsq = c.delx * c.delx + c.dely * c.dely + c.delz * c.delz;
      const double radsum = rad[i] + rad[j];
      double* shear = list.shear(k);
      if (c.rsq >= radsum * radsum) {
        shear[0] = shear[1] = shear[2] = 0.0;
        continue;
      }
      c.radi = rad[i];
      c.radj = rad[j];
      c.meff = mass[i] * mass[j] / (mass[i] + mass[j]);
      c.vr1 = vx[i] - vx[j];
      c.vr2 = vy[i] - vy[j];
      c.vr3 = vz[i] - vz[j];
      if constexpr (kAffine) {
        c.vr1 += L(0, 0) * c.delx + L(0, 1) * c.dely + L(0, 2) * c.delz;
        c.vr2 += L(1, 1) * c.dely + L(1, 2) * c.delz;
        c.vr3 += L(2, 2) * c.delz;
      }
      c.sw1 = spin_sum(c.radi, wx[i], c.radj, wx[j]);
      c.sw2 = spin_sum(c.radi, wy[i], c.radj, wy[j]);
      c.sw3 = spin_sum(c.radi, wz[i], c.radj, wz[j]);
      contact(c, shear, out);
      fx[i] += out.fx;
      fy[i] += out.fy;
      fz[i] += out.fz;
      tx[i] -= c.radi * out.tor1;
      ty[i] -= c.radi * out.tor2;
      tz[i] -= c.radi * out.tor3;
      fx[j] -= out.fx;
      fy[j] -= out.fy;
      fz[j] -= out.fz;
      tx[j] -= c.radj * out.tor1;
      ty[j] -= c.radj * out.tor2;
      tz[j] -= c.radj * out.tor3;
      if constexpr (kLevel != TallyLevel::kNone) {
        const Vec3 d(c.delx, c.dely, c.delz);
        const Vec3 f(out.fx, out.fy, out.fz);
        tally->virial += f * d.transpose();
      }
      if constexpr (kLevel == TallyLevel::kFull) engine::internal::tally_observables(c, out, shear, *call.params, *tally);
    }
  }
}

template <TallyLevel kLevel>
void dispatch(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
              ContactTally* tally, bool affine) {
  affine ? pair_loop<kLevel, true>(p, box, list, call, tally)
         : pair_loop<kLevel, false>(p, box, list, call, tally);
}

}  // namespace

void reference_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
                              ContactTally* tally, TallyLevel level) {
  p.zero_forces();
  const bool affine = call.params->contact_velocity == ContactVelocity::kFull &&
                      call.velocity_gradient != Mat3::Zero();
  if (!tally) level = TallyLevel::kNone;
  if (tally) *tally = ContactTally{};
  switch (level) {
    case TallyLevel::kNone:
      return dispatch<TallyLevel::kNone>(p, box, list, call, tally, affine);
    case TallyLevel::kVirial:
      return dispatch<TallyLevel::kVirial>(p, box, list, call, tally, affine);
    case TallyLevel::kFull:
      return dispatch<TallyLevel::kFull>(p, box, list, call, tally, affine);
  }
}

}  // namespace flowarrest::testing
