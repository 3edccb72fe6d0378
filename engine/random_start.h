#pragma once
// A dilute random start: non-overlapping spheres at a given volume fraction in a cubic cell,
// at rest, reproducible bit for bit from the seed.
#include <cstdint>
#include <stdexcept>

#include "engine/box.h"
#include "engine/particles.h"

namespace flowarrest {

struct RandomStartSpec {
  long n = 1000;
  double phi = 0.1;           // solid volume fraction
  double diameter_min = 0.9;  // diameters uniform in [min, max]
  double diameter_max = 1.1;
  std::uint64_t seed = 1;
};

class PlacementError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RandomStart {
  Particles particles;
  TriclinicBox box;
};

// Random sequential placement. Throws PlacementError when a sphere finds no free spot, which
// happens as phi approaches the random-sequential-addition limit (about 0.38 for spheres).
RandomStart make_random_start(const RandomStartSpec& spec);

}  // namespace flowarrest
