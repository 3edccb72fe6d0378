#pragma once
// The contact loop's working data (contact_forces.cc): pair blocks laid out for vector
// registers, the particles' gather records and the summed force records.
#include <cstddef>
#include <vector>

namespace flowarrest::engine::internal {

// Pairs go in blocks of kLanes, each field of a block contiguous: one vector register per
// field for the contact law, and one base address per block for the passes that fill and read
// it.
inline constexpr std::size_t kLanes = 8;

struct alignas(64) PairBlock {
  double delx[kLanes], dely[kLanes], delz[kLanes], rsq[kLanes];
  // The pair's particles, copied so that the contact law reads only this block.
  double radi[kLanes], radj[kLanes], meff[kLanes];
  double vr1[kLanes], vr2[kLanes], vr3[kLanes];
  double sw1[kLanes], sw2[kLanes], sw3[kLanes];  // r_i w_i + r_j w_j
  double s1[kLanes], s2[kLanes], s3[kLanes];  // contact history: in, then updated
  double fx[kLanes], fy[kLanes], fz[kLanes], tor1[kLanes], tor2[kLanes], tor3[kLanes], ccel[kLanes];
  int j[kLanes];  // the pair's second particle
};

// What the collect pass reads of a particle, in one record: a pair's second particle costs two
// cache lines instead of one line in each of eleven arrays. 96 bytes, 32-aligned, so every
// record lies across exactly two lines.
struct alignas(32) GatherRecord {
  double x, y, z, radius, mass, vx, vy, vz, wx, wy, wz, unused;
};

// A particle's summed force and torque, one cache line: the apply pass's scatter to a pair's
// second particle touches one line instead of one in each of six arrays.
struct alignas(64) ForceRecord {
  double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
};

// A chunk of the candidate pairs of one force call; kept between calls so that the step loop
// does not allocate, and small, so that it stays in cache.
struct ContactBatch {
  std::vector<PairBlock> blocks;
  void reserve(std::size_t pairs);  // grows only
  std::size_t memory_bytes() const;
};

// What a ContactForces keeps between calls, so that the step loop does not allocate.
struct ContactForcesState {
  ContactBatch batch;
  std::vector<GatherRecord> records;       // the particles' records, refilled every call
  std::vector<ForceRecord> force_records;  // the last call's forces and torques
};

}  // namespace flowarrest::engine::internal
