#pragma once
// Checkpoint encoders for the engine's value types that hold Eigen matrices (not trivially
// copyable, so BinaryWriter::put does not take them).
#include "engine/box.h"
#include "engine/contact_forces.h"
#include "engine/internal/binary_io.h"

namespace flowarrest::internal {

inline void put_matrix(BinaryWriter& w, const Mat3& m) {
  for (int k = 0; k < 9; ++k) w.put(m.data()[k]);
}
inline Mat3 get_matrix(BinaryReader& r) {
  Mat3 m;
  for (int k = 0; k < 9; ++k) m.data()[k] = r.get<double>();
  return m;
}

inline void put_box(BinaryWriter& w, const TriclinicBox& b) {
  for (int k = 0; k < 3; ++k) w.put(b.lo()[k]);
  put_matrix(w, b.h());
}
inline TriclinicBox get_box(BinaryReader& r) {
  Vec3 lo;
  for (int k = 0; k < 3; ++k) lo[k] = r.get<double>();
  return TriclinicBox::from_matrix(lo, get_matrix(r));
}

inline void put_tally(BinaryWriter& w, const ContactTally& t) {
  put_matrix(w, t.virial);
  put_matrix(w, t.normals);
  w.put(t.contacts);
  w.put(t.overlaps);
  w.put(t.sliding);
  w.put(t.potential_energy);
}
inline ContactTally get_tally(BinaryReader& r) {
  ContactTally t;
  t.virial = get_matrix(r);
  t.normals = get_matrix(r);
  t.contacts = r.get<long>();
  t.overlaps = r.get<long>();
  t.sliding = r.get<long>();
  t.potential_energy = r.get<double>();
  return t;
}

}  // namespace flowarrest::internal
