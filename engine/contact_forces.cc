#include "engine/contact_forces.h"

#include <cmath>

namespace flowarrest {

namespace {

// Sums of one force call kept in registers while the loop runs (the compiler cannot keep
// them in *tally, which might alias the force arrays).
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

// Everything but forces and the virial, for the observables (TallyLevel::kFull).
void tally_observables(const ContactInput& c, const ContactOutput& out, const double* shear,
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

template <TallyLevel kLevel, bool kAffine>
void pair_loop(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
               ContactTally* tally) {
  const HookeHistoryEvaluator contact(*call.params, call.dt, call.update_history);
  const auto shifts = NeighborList::image_shifts(box);
  const Mat3& L = call.velocity_gradient;
  const double l00 = L(0, 0), l01 = L(0, 1), l02 = L(0, 2), l11 = L(1, 1), l12 = L(1, 2), l22 = L(2, 2);
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict mass = p.mass.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  double* __restrict tx = p.tx.data();
  double* __restrict ty = p.ty.data();
  double* __restrict tz = p.tz.data();
  const std::size_t n = p.size();
  VirialSums virial;
  ContactInput c;
  ContactOutput out;
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], radi = rad[i], mi = mass[i];
    const double vxi = vx[i], vyi = vy[i], vzi = vz[i];
    // Forces and torques on i, summed here and added once.
    double fxi = 0, fyi = 0, fzi = 0, txi = 0, tyi = 0, tzi = 0;
    const int end = list.end(i);
    for (int k = list.begin(i); k < end; ++k) {
      const int j = list.neighbor(k);
      const Vec3& shift = shifts[list.image(k)];
      c.delx = xi - x[j] - shift[0];
      c.dely = yi - y[j] - shift[1];
      c.delz = zi - z[j] - shift[2];
      c.rsq = c.delx * c.delx + c.dely * c.dely + c.delz * c.delz;
      const double radsum = radi + rad[j];
      double* shear = list.shear(k);
      if (c.rsq >= radsum * radsum) {
        shear[0] = shear[1] = shear[2] = 0.0;
        continue;
      }
      c.radi = radi;
      c.radj = rad[j];
      c.meff = mi * mass[j] / (mi + mass[j]);
      c.vr1 = vxi - vx[j];
      c.vr2 = vyi - vy[j];
      c.vr3 = vzi - vz[j];
      if constexpr (kAffine) {
        c.vr1 += l00 * c.delx + l01 * c.dely + l02 * c.delz;
        c.vr2 += l11 * c.dely + l12 * c.delz;
        c.vr3 += l22 * c.delz;
      }
      c.wi1 = wx[i];
      c.wi2 = wy[i];
      c.wi3 = wz[i];
      c.wj1 = wx[j];
      c.wj2 = wy[j];
      c.wj3 = wz[j];
      contact(c, shear, out);
      fxi += out.fx;
      fyi += out.fy;
      fzi += out.fz;
      txi -= radi * out.tor1;
      tyi -= radi * out.tor2;
      tzi -= radi * out.tor3;
      fx[j] -= out.fx;
      fy[j] -= out.fy;
      fz[j] -= out.fz;
      tx[j] -= c.radj * out.tor1;
      ty[j] -= c.radj * out.tor2;
      tz[j] -= c.radj * out.tor3;
      if constexpr (kLevel != TallyLevel::kNone) virial.add(out.fx, out.fy, out.fz, c.delx, c.dely, c.delz);
      if constexpr (kLevel == TallyLevel::kFull) tally_observables(c, out, shear, *call.params, *tally);
    }
    fx[i] += fxi;
    fy[i] += fyi;
    fz[i] += fzi;
    tx[i] += txi;
    ty[i] += tyi;
    tz[i] += tzi;
  }
  if constexpr (kLevel != TallyLevel::kNone) tally->virial = virial.matrix();
}

template <TallyLevel kLevel>
void dispatch(Particles& p, const TriclinicBox& box, NeighborList& list, const ForceCall& call,
              ContactTally* tally, bool affine) {
  affine ? pair_loop<kLevel, true>(p, box, list, call, tally)
         : pair_loop<kLevel, false>(p, box, list, call, tally);
}

}  // namespace

void compute_contact_forces(Particles& p, const TriclinicBox& box, NeighborList& list,
                            const ForceCall& call, ContactTally* tally, TallyLevel level) {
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

}  // namespace flowarrest
