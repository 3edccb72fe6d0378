#pragma once
// TriclinicBox: the periodic simulation cell, a value type.
//
// Invariants (checked by the constructor):
//   * H is upper triangular with positive diagonal (LAMMPS "restricted triclinic"):
//         H = [[lx, xy, xz],
//              [ 0, ly, yz],
//              [ 0,  0, lz]]
//     Its columns are the cell vectors a = (lx,0,0), b = (xy,ly,0), c = (xz,yz,lz).
//   * A Cartesian point r has reduced coordinates s = H^-1 (r - lo); the primary image has
//     every s_k in [0, 1).
//
// The minimum image is found by rounding reduced coordinates. That is exact for any pair
// closer than half the smallest perpendicular width (the spacing between opposite faces),
// whatever the tilts, because a lattice vector with a non-zero k-th component is at least
// width_k long. Callers that need images within a range rc therefore require
// min_width() >= 2 rc; see NeighborList.
#include <array>

#include "engine/vec3.h"

namespace flowarrest {

struct FlipCount {
  int xy = 0, xz = 0, yz = 0;  // box lengths added to each tilt (+1, -1 or 0)
  bool any() const { return xy != 0 || xz != 0 || yz != 0; }
};

class TriclinicBox {
 public:
  // LAMMPS moves a tilt by one box length once it leaves +-(0.5 + kFlipMargin) of that length.
  static constexpr double kFlipMargin = 0.1;

  TriclinicBox() : TriclinicBox(Vec3::Zero(), 1, 1, 1, 0, 0, 0) {}
  TriclinicBox(const Vec3& lo, double lx, double ly, double lz, double xy, double xz, double yz);
  static TriclinicBox cubic(double length) {
    return TriclinicBox(Vec3::Zero(), length, length, length, 0, 0, 0);
  }
  // An upper-triangular matrix; throws std::invalid_argument otherwise.
  static TriclinicBox from_matrix(const Vec3& lo, const Mat3& h);

  const Vec3& lo() const { return lo_; }
  const Mat3& h() const { return h_; }
  const Mat3& h_inverse() const { return h_inv_; }
  double lx() const { return h_(0, 0); }
  double ly() const { return h_(1, 1); }
  double lz() const { return h_(2, 2); }
  double xy() const { return h_(0, 1); }
  double xz() const { return h_(0, 2); }
  double yz() const { return h_(1, 2); }
  double volume() const { return lx() * ly() * lz(); }

  // Distance between the two faces of the cell normal to each reduced axis.
  Vec3 perpendicular_widths() const;
  double min_width() const { return perpendicular_widths().minCoeff(); }

  Vec3 to_reduced(const Vec3& r) const { return h_inv_ * (r - lo_); }
  Vec3 to_cartesian(const Vec3& s) const { return lo_ + h_ * s; }
  // The lattice vector H n.
  Vec3 lattice_vector(int nx, int ny, int nz) const {
    return Vec3(nx * lx() + ny * xy() + nz * xz(), ny * ly() + nz * yz(), nz * lz());
  }
  // Shortest image of a separation vector; exact when that image is shorter than
  // min_width()/2 (see the class comment).
  Vec3 minimum_image(const Vec3& d) const;
  // The lattice vector to subtract from r so that it lies in the primary cell; zero when it
  // already does, so that points inside are left bit-for-bit unchanged.
  Vec3 wrap_shift(const Vec3& r) const;

  // Whether any tilt is beyond the LAMMPS flip threshold.
  bool needs_flip() const;
  // Applies LAMMPS's flips (fix deform / fix nh pre_exchange order: yz first, which also
  // moves xz by -xy, then xz, then xy). The lattice is unchanged; only its basis changes.
  FlipCount flipped(TriclinicBox* out) const;

  // Same cell with a new H (upper triangular) and the same origin.
  TriclinicBox with_matrix(const Mat3& h) const { return from_matrix(lo_, h); }

  bool operator==(const TriclinicBox& o) const { return lo_ == o.lo_ && h_ == o.h_; }

 private:
  Vec3 lo_;
  Mat3 h_;
  Mat3 h_inv_;
};

}  // namespace flowarrest
