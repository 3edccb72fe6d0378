#pragma once
// LAMMPS data files, atom_style sphere: the interchange format for initial configurations
// (LAMMPS write_data -> flowarrest, and back).
//
// Accepted subset, and why:
//   * Header: "N atoms", "M atom types", "xlo xhi", "ylo yhi", "zlo zhi" (required) and
//     "xy xz yz" (optional). Topology counts, "extra ..." keywords and the like are rejected,
//     even when zero, because a file that mentions them was written for another atom style.
//   * Sections: "Atoms" (style comment, if present, must be "# sphere"), optional
//     "Velocities", and "Masses", which is checked but ignored: with atom_style sphere each
//     atom's density, not its type, decides its mass. Any other section is an error.
//   * Atoms lines: atom-ID atom-type diameter density x y z [ix iy iz]. Image flags are
//     checked to be integers and then discarded; positions are stored as written, not
//     unwrapped, since the engine wraps positions into the primary cell and does not track
//     unwrapped trajectories.
//   * Velocities lines: atom-ID vx vy vz omegax omegay omegaz, matched by atom-ID; when the
//     section is present it must cover every atom.
// Particles come out in increasing atom-ID order; forces and torques are zero.
//
// Every error is a DataFileError whose message is one line, "<file>:<line>: <field>: ...",
// or "<file>: ..." when no single line is at fault.
#include <iosfwd>
#include <stdexcept>
#include <string>

#include "engine/box.h"
#include "engine/particles.h"
#include "engine/system_state.h"

namespace flowarrest {

class DataFileError : public std::runtime_error {
 public:
  using runtime_error::runtime_error;
};

SystemState read_lammps_data(const std::string& path);
SystemState parse_lammps_data(std::istream& in, const std::string& name_for_errors);

// Writes an atom_style sphere data file with "Atoms # sphere" (density = mass over the
// sphere's volume) and a Velocities section, numbers in %.17g. Reading it back reproduces
// positions, velocities, radii, ids and types exactly, and masses exactly when they were set
// from a density (Particles::add, a LAMMPS file: a rounded product m = fl(V rho) comes back
// from fl(V fl(m / V)), which the round-trip test checks), else to round-off; the box
// lengths are exact when lo is zero and otherwise to round-off, because the file stores lo
// and hi rather than lengths.
void write_lammps_data(std::ostream& out, const Particles& p, const TriclinicBox& box);

}  // namespace flowarrest
