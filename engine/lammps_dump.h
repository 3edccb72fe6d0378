#pragma once
// LAMMPS text dumps ("dump custom"): the trajectory format OVITO opens, and the one LAMMPS
// reference runs are compared through.
#include <iosfwd>
#include <string>
#include <vector>

#include "engine/box.h"
#include "engine/lammps_data.h"  // DataFileError
#include "engine/particles.h"

namespace flowarrest {

// Writes one snapshot: ITEM: TIMESTEP, ITEM: NUMBER OF ATOMS, ITEM: BOX BOUNDS xy xz yz pp pp pp
// and ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz,
// rows in particle order, numbers in %.17g so that they read back exactly.
//
// The bounds lines follow LAMMPS's triclinic convention: they hold the bounding box of the
// tilted cell plus the tilts,
//   xlo_bound = xlo + min(0, xy, xz, xy + xz)   xhi_bound = xhi + max(0, xy, xz, xy + xz)
//   ylo_bound = ylo + min(0, yz)                yhi_bound = yhi + max(0, yz)
// as the lines "xlo_bound xhi_bound xy", "ylo_bound yhi_bound xz", "zlo zhi yz".
void write_lammps_dump(std::ostream& out, long timestep, const Particles& p,
                       const TriclinicBox& box);

struct DumpSnapshot {
  long timestep = 0;
  TriclinicBox box;
  std::vector<std::string> columns;       // names from the ITEM: ATOMS line
  std::vector<std::vector<double>> rows;  // rows[atom][column], in file order

  // Index of the named column, -1 when absent.
  int column(const std::string& name) const;
  // rows[row][column(name)]; throws std::out_of_range when either is absent.
  double value(std::size_t row, const std::string& name) const;
};

// Reads every snapshot of a text dump with orthogonal ("ITEM: BOX BOUNDS pp pp pp") or
// triclinic ("ITEM: BOX BOUNDS xy xz yz pp pp pp") bounds, undoing the bounding-box
// convention above to recover the cell; boundary flags are not kept. ITEM: UNITS and
// ITEM: TIME (written by dump_modify units/time) are skipped. Atom values must be numbers
// but may be non-finite, so that a dump of a run that blew up can still be inspected.
// Throws DataFileError ("<file>:<line>: ...") on malformed input or when there is no
// snapshot at all.
std::vector<DumpSnapshot> read_lammps_dump(const std::string& path);
std::vector<DumpSnapshot> parse_lammps_dump(std::istream& in, const std::string& name_for_errors);

}  // namespace flowarrest
