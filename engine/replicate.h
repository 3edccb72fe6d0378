#pragma once
// A periodic state repeated along its cell's lattice vectors: copies (a, b, c) of every
// particle at x + H (a, b, c) in a cell with H' = H diag(nx, ny, nz). Every particle of every
// copy then has the environment of its original (the original's periodic images become real
// neighbours), so the copies' forces are the original's: a larger system with the same local
// structure, for measuring what the size alone costs.
#include <array>

#include "engine/lammps_data.h"

namespace flowarrest {

// Copies along the cell's three lattice vectors, each at least 1.
using Copies = std::array<int, 3>;

// Positions, velocities, spins, radii, masses and types are copied; forces and torques are
// zero. Labels run 1, 2, ... copy after copy (the last axis fastest), each copy in the
// original's order. Throws std::invalid_argument for a count below 1.
SystemState replicate(const SystemState& state, const Copies& copies);

}  // namespace flowarrest
