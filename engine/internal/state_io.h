#pragma once
// Checkpoint encoders for the engine's value types that hold Eigen matrices (not trivially
// copyable, so BinaryWriter::put does not take them): matrices, the cell, the contact tally
// and a Sample.
#include "engine/box.h"
#include "engine/contact_forces.h"
#include "engine/internal/binary_io.h"
#include "engine/observables.h"

namespace flowarrest::engine::internal {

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

// Every field of a Sample, in declaration order.
static_assert(sizeof(Sample) == 53 * sizeof(double), "a new Sample field must be checkpointed too");
inline void put_sample(BinaryWriter& w, const Sample& s) {
  w.put(s.step);
  for (double v : {s.time, s.volume, s.phi}) w.put(v);
  put_matrix(w, s.stress);
  for (double v : {s.pressure, s.shear_stress, s.stress_ratio}) w.put(v);
  w.put(s.contacts);
  w.put(s.sliding);
  w.put(s.coordination);
  put_matrix(w, s.fabric);
  for (double v : {s.fabric_anisotropy, s.kinetic_translational, s.kinetic_rotational, s.potential}) {
    w.put(v);
  }
  put_matrix(w, s.velocity_gradient);
  for (double v : {s.strain_rate, s.inertial_number, s.cell_kinetic, s.applied_work, s.lx, s.ly,
                   s.lz, s.xy, s.xz, s.yz}) {
    w.put(v);
  }
  w.put(s.flips);
  w.put(s.neighbor_builds);
}
inline Sample get_sample(BinaryReader& r) {
  Sample s;
  s.step = r.get<long>();
  for (double* v : {&s.time, &s.volume, &s.phi}) *v = r.get<double>();
  s.stress = get_matrix(r);
  for (double* v : {&s.pressure, &s.shear_stress, &s.stress_ratio}) *v = r.get<double>();
  s.contacts = r.get<long>();
  s.sliding = r.get<long>();
  s.coordination = r.get<double>();
  s.fabric = get_matrix(r);
  for (double* v : {&s.fabric_anisotropy, &s.kinetic_translational, &s.kinetic_rotational,
                    &s.potential}) {
    *v = r.get<double>();
  }
  s.velocity_gradient = get_matrix(r);
  for (double* v : {&s.strain_rate, &s.inertial_number, &s.cell_kinetic, &s.applied_work, &s.lx,
                    &s.ly, &s.lz, &s.xy, &s.xz, &s.yz}) {
    *v = r.get<double>();
  }
  s.flips = r.get<long>();
  s.neighbor_builds = r.get<long>();
  return s;
}

}  // namespace flowarrest::engine::internal
