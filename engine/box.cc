#include "engine/box.h"

#include <cmath>
#include <stdexcept>

namespace flowarrest {

TriclinicBox::TriclinicBox(const Vec3& lo, double lx, double ly, double lz, double xy, double xz,
                           double yz)
    : lo_(lo) {
  if (!(lx > 0 && ly > 0 && lz > 0) || !std::isfinite(lx) || !std::isfinite(ly) ||
      !std::isfinite(lz) || !std::isfinite(xy) || !std::isfinite(xz) || !std::isfinite(yz)) {
    throw std::invalid_argument("box lengths must be positive and finite");
  }
  h_ << lx, xy, xz, 0, ly, yz, 0, 0, lz;
  // Closed form of the inverse of an upper-triangular matrix: cheaper and better conditioned
  // than a general inverse.
  h_inv_ << 1 / lx, -xy / (lx * ly), (xy * yz - ly * xz) / (lx * ly * lz), 0, 1 / ly,
      -yz / (ly * lz), 0, 0, 1 / lz;
}

TriclinicBox TriclinicBox::from_matrix(const Vec3& lo, const Mat3& h) {
  if (h(1, 0) != 0 || h(2, 0) != 0 || h(2, 1) != 0) {
    throw std::invalid_argument("cell matrix must be upper triangular");
  }
  return TriclinicBox(lo, h(0, 0), h(1, 1), h(2, 2), h(0, 1), h(0, 2), h(1, 2));
}

Vec3 TriclinicBox::perpendicular_widths() const {
  // Width k is 1/|row k of H^-1|: the rows of H^-1 are the reciprocal vectors.
  return Vec3(1 / h_inv_.row(0).norm(), 1 / h_inv_.row(1).norm(), 1 / h_inv_.row(2).norm());
}

Vec3 TriclinicBox::minimum_image(const Vec3& d) const {
  Vec3 s = h_inv_ * d;
  return d - lattice_vector(static_cast<int>(std::nearbyint(s[0])),
                            static_cast<int>(std::nearbyint(s[1])),
                            static_cast<int>(std::nearbyint(s[2])));
}

Vec3 TriclinicBox::wrap_shift(const Vec3& r) const {
  Vec3 s = to_reduced(r);
  int n[3];
  for (int k = 0; k < 3; ++k) {
    n[k] = static_cast<int>(std::floor(s[k]));
  }
  return lattice_vector(n[0], n[1], n[2]);
}

bool TriclinicBox::needs_flip() const {
  const double xmax = (0.5 + kFlipMargin) * lx();
  const double ymax = (0.5 + kFlipMargin) * ly();
  return yz() < -ymax || yz() >= ymax || xz() < -xmax || xz() >= xmax || xy() < -xmax ||
         xy() >= xmax;
}

FlipCount TriclinicBox::flipped(TriclinicBox* out) const {
  const double xmax = (0.5 + kFlipMargin) * lx();
  const double ymax = (0.5 + kFlipMargin) * ly();
  double xy_ = xy(), xz_ = xz(), yz_ = yz();
  FlipCount f;
  if (yz_ < -ymax) {
    yz_ += ly();
    xz_ += xy_;
    f.yz = 1;
  } else if (yz_ >= ymax) {
    yz_ -= ly();
    xz_ -= xy_;
    f.yz = -1;
  }
  if (xz_ < -xmax) {
    xz_ += lx();
    f.xz = 1;
  } else if (xz_ >= xmax) {
    xz_ -= lx();
    f.xz = -1;
  }
  if (xy_ < -xmax) {
    xy_ += lx();
    f.xy = 1;
  } else if (xy_ >= xmax) {
    xy_ -= lx();
    f.xy = -1;
  }
  *out = TriclinicBox(lo_, lx(), ly(), lz(), xy_, xz_, yz_);
  return f;
}

}  // namespace flowarrest
