#pragma once
// The instruction-set levels the engine's hot loops were compiled for (engine/internal/
// cpu_clones.h), and the one the loader picked for this CPU: what `flowarrest --version`
// reports, so that a user can tell what a copied binary runs on a cluster's nodes.
#include <string>
#include <vector>

namespace flowarrest {

struct SimdLevels {
  std::vector<std::string> compiled;  // widest first, e.g. "x86-64-v4 (AVX-512)"
  std::string running;                // the one of them this CPU runs
};

SimdLevels simd_levels();

}  // namespace flowarrest
