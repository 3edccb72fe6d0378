#pragma once
// The thermo table of a LAMMPS log file (log.lammps, or -log FILE): the rows LAMMPS prints
// during its runs under the header of `thermo_style custom`, as numbers.
//
// What is read, and why:
//   * A run's table starts at a header line whose first word is "Step" and ends at the run's
//     "Loop time of ..." line. Several runs are concatenated, provided each header names the
//     same columns as the first; the first row of a later run, which repeats the step the
//     previous run ended on, is dropped.
//   * Inside a table, "WARNING ..." lines (LAMMPS prints them between rows) and blank lines
//     are skipped; every other line must be a row of as many numbers as the header has
//     columns. "nan" and "inf" are numbers here: a diverged run is judged, not refused.
//   * Steps must increase; a log that ends inside a run (LAMMPS killed or crashed) or stops at
//     an "ERROR ..." line is refused rather than read in part.
// Every error is a LammpsLogError whose message is one line, "<file>:<line>: ..." (naming the
// column when one value is at fault), or "<file>: ..." when no single line is.
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace flowarrest {

class LammpsLogError : public std::runtime_error {
 public:
  using runtime_error::runtime_error;
};

struct ThermoTable {
  std::string source;                    // the file, as messages name it
  std::vector<std::string> columns;      // the header's names, as LAMMPS prints them
  long header_line = 0;                  // line of the first run's header
  std::vector<std::vector<double>> rows;
  std::vector<long> lines;               // each row's line in the file

  // The index of a column. Throws LammpsLogError "<file>:<header line>: no column '<name>'
  // in the thermo header (<why>)".
  std::size_t column(std::string_view name, std::string_view why) const;
};

ThermoTable read_lammps_thermo(const std::string& path);
ThermoTable parse_lammps_thermo(std::istream& in, const std::string& name_for_errors);

}  // namespace flowarrest
