#pragma once
// The particles and the cell a run starts from: a random start, a data file's contents or a
// finished run's final state.
#include "engine/box.h"
#include "engine/particles.h"

namespace flowarrest {

struct SystemState {
  Particles particles;
  TriclinicBox box;
};

}  // namespace flowarrest
