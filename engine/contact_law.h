#pragma once
// The per-pair contact law, kept apart from the neighbour loop (HOOMD-blue's evaluator style):
// a linear spring-dashpot with tangential history and a Coulomb cap, at parity with LAMMPS
// `pair gran/hooke/history` with dampflag 1 (docs/contact-law.md gives it as equations):
//   F_n = (k_n delta - m_eff nu_n v_n) n,
//   s += v_tr dt, then s -= (s.n) n,   F_t = -k_t s - m_eff nu_t v_tr,
//   |F_t| > mu_s |F_n|: F_t and s rescaled onto the cap,
//   torque_i = -r_i n x F_t, torque_j = -r_j n x F_t.
// The arithmetic follows LAMMPS's pair_gran_hooke_history.cpp term by term and in the same
// order, so the two agree to round-off (docs/contact-law.md, section 8). Three rewrites save
// time without changing the law: 1/r^2 is (1/r)^2, the history's magnitude is only ever tested
// against zero (so its square is), and the Coulomb test compares squares, taking the square
// root only for a pair that slides.
//
// Contract: the evaluator is called for every candidate pair, touching or not, and has no
// branch on it; for a pair apart (r >= r_i + r_j) its results may be inf or NaN, and the
// caller (contact_forces.cc) discards them, applies no force and resets the history.
#include <cmath>
#include <string>

namespace flowarrest {

// Relative velocity at a contact. "full" adds the affine part L (x_i - x_j) of a deforming
// cell to the peculiar velocities; "peculiar" drops it, as stock LAMMPS does under its
// barostat. In a fixed cell the two agree.
enum class ContactVelocity { kFull, kPeculiar };

struct ContactParams {
  double k_n = 1.0;    // normal stiffness
  double k_t = 1.0;    // tangential stiffness
  double nu_n = 0.5;   // normal damping rate (dashpot on the effective mass)
  double nu_t = 0.25;  // tangential damping rate
  double mu_s = 0.3;   // Coulomb friction coefficient
  ContactVelocity contact_velocity = ContactVelocity::kFull;
};

// Geometry and kinematics of one touching pair, i and j: del = x_i - x_j (nearest image),
// v = relative translational velocity v_i - v_j (plus the affine part in "full" mode).
struct ContactInput {
  double delx, dely, delz, rsq;
  double radi, radj;
  double meff;
  double vr1, vr2, vr3;
  // The spins as the law sees them, r_i w_i + r_j w_j (see spin_sum): only their sum enters,
  // so a caller that loops over pairs forms it once and passes three numbers instead of six.
  double sw1, sw2, sw3;
};

// One component of r_i w_i + r_j w_j, LAMMPS's expression for the rolling part before its 1/r.
inline double spin_sum(double radi, double wi, double radj, double wj) { return radi * wi + radj * wj; }

struct ContactOutput {
  double fx, fy, fz;        // force on i (j receives the opposite)
  double tor1, tor2, tor3;  // torque arm term: torque_i -= radi*tor, torque_j -= radj*tor
  double ccel;              // normal force magnitude over r (k_n delta - damping)/r
};

class HookeHistoryEvaluator {
 public:
  // update_history is false only in the set-up force call before step 1, as in LAMMPS.
  HookeHistoryEvaluator(const ContactParams& p, double dt, bool update_history)
      : kn_(p.k_n), kt_(p.k_t), gamman_(p.nu_n), gammat_(p.nu_t), xmu_(p.mu_s),
        history_dt_(update_history ? dt : 0.0), projection_(update_history ? 1.0 : 0.0) {}

  // The steps carry the labels LAMMPS's PairGranHookeHistory::compute gives them, so that the
  // two read side by side; the caller has formed the "relative translational velocity" (vr) and
  // the spin sum, and found the pair touching.
  void operator()(const ContactInput& c, double* shear, ContactOutput& out) const {
    const double r = std::sqrt(c.rsq);
    const double rinv = 1.0 / r;
    const double rsqinv = rinv * rinv;
    const double radsum = c.radi + c.radj;

    // normal component
    const double vnnr = c.vr1 * c.delx + c.vr2 * c.dely + c.vr3 * c.delz;
    const double vn1 = c.delx * vnnr * rsqinv;
    const double vn2 = c.dely * vnnr * rsqinv;
    const double vn3 = c.delz * vnnr * rsqinv;
    // tangential component
    const double vt1 = c.vr1 - vn1;
    const double vt2 = c.vr2 - vn2;
    const double vt3 = c.vr3 - vn3;

    // relative rotational velocity
    const double wr1 = c.sw1 * rinv;
    const double wr2 = c.sw2 * rinv;
    const double wr3 = c.sw3 * rinv;

    // normal forces = Hookian contact + normal velocity damping (meff, the effective mass of
    // the pair, is the caller's: m_i m_j / (m_i + m_j); no rigid bodies or frozen particles)
    const double damp = c.meff * gamman_ * vnnr * rsqinv;
    const double ccel = kn_ * (radsum - r) * rinv - damp;

    // relative velocities
    const double vtr1 = vt1 - (c.delz * wr2 - c.dely * wr3);
    const double vtr2 = vt2 - (c.delx * wr3 - c.delz * wr1);
    const double vtr3 = vt3 - (c.dely * wr1 - c.delx * wr2);

    // shear history effects. In the set-up call (no update) the increment and the projection are multiplied by zero,
    // which leaves the history's value unchanged (at most the sign of a zero component
    // differs); otherwise by one, which is exact.
    double s1 = shear[0] + vtr1 * history_dt_;
    double s2 = shear[1] + vtr2 * history_dt_;
    double s3 = shear[2] + vtr3 * history_dt_;
    // LAMMPS measures the history before projecting it: a zero history means "no spring yet"
    // (its shrmag != 0.0).
    const bool has_spring = s1 * s1 + s2 * s2 + s3 * s3 != 0.0;
    // rotate shear displacements (LAMMPS's `if (shearupdate)` is the factor projection_)
    const double rsht = projection_ * ((s1 * c.delx + s2 * c.dely + s3 * c.delz) * rsqinv);
    s1 -= rsht * c.delx;
    s2 -= rsht * c.dely;
    s3 -= rsht * c.delz;

    // tangential forces = shear + tangential velocity damping
    const double mg = c.meff * gammat_;
    double fs1 = -(kt_ * s1 + mg * vtr1);
    double fs2 = -(kt_ * s2 + mg * vtr2);
    double fs3 = -(kt_ * s3 + mg * vtr3);

    // rescale frictional displacements and forces if needed. The cap uses the total normal
    // force, damping included. LAMMPS's branches
    //   if (fs > fn) { if (shrmag != 0.0) { rescale shear and fs by fn/fs } else fs = 0; }
    // are written as selects, so that a batch of contacts vectorises.
    const double fs_squared = fs1 * fs1 + fs2 * fs2 + fs3 * fs3;
    const double fn = xmu_ * std::fabs(ccel * r);
    const bool slides = fs_squared > fn * fn;  // fs > fn, compared squared
    // Computed for every pair (inf or NaN where unused) so that no division sits in a branch.
    const double cap_ratio = fn / std::sqrt(fs_squared);
    const double ratio = has_spring ? cap_ratio : 0.0;  // fn/fs, or the `else fs = 0` branch
    const bool rescale = slides & has_spring;           // the inner branch, which moves the history
    shear[0] = rescale ? ratio * (s1 + mg * vtr1 / kt_) - mg * vtr1 / kt_ : s1;
    shear[1] = rescale ? ratio * (s2 + mg * vtr2 / kt_) - mg * vtr2 / kt_ : s2;
    shear[2] = rescale ? ratio * (s3 + mg * vtr3 / kt_) - mg * vtr3 / kt_ : s3;
    // The outer branch: scaled by fn/fs when there is a spring, zeroed when there is none.
    fs1 = slides ? fs1 * ratio : fs1;
    fs2 = slides ? fs2 * ratio : fs2;
    fs3 = slides ? fs3 * ratio : fs3;

    // forces & torques (the caller adds them to i and subtracts them from j)
    out.fx = c.delx * ccel + fs1;
    out.fy = c.dely * ccel + fs2;
    out.fz = c.delz * ccel + fs3;
    out.tor1 = rinv * (c.dely * fs3 - c.delz * fs2);
    out.tor2 = rinv * (c.delz * fs1 - c.delx * fs3);
    out.tor3 = rinv * (c.delx * fs2 - c.dely * fs1);
    out.ccel = ccel;
  }

 private:
  double kn_, kt_, gamman_, gammat_, xmu_;
  double history_dt_;  // dt, or 0 in the set-up call
  double projection_;  // 1, or 0 in the set-up call
};

// Binary collision time of two particles of mass m (m_eff = m/2):
// t_c = pi (2 k_n/m - nu_n^2/4)^(-1/2). For the defaults, t_c = 2.257 sqrt(m/k_n).
inline double collision_time(const ContactParams& p, double mass = 1.0) {
  return M_PI / std::sqrt(2.0 * p.k_n / mass - p.nu_n * p.nu_n / 4.0);
}

std::string to_string(ContactVelocity v);

}  // namespace flowarrest
