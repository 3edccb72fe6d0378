#pragma once
// Samples (observables.h) from the thermo table of a stress-controlled LAMMPS run, so that
// the run can be judged by RunJudge exactly as a flowarrest run is.
//
// The table must have the columns kThermoSampleColumns, which bench/lammps/in.crosscheck
// prints:
//   Step Time                 step and simulation time
//   Lx Ly Lz Xy Xz Yz         the cell H (LAMMPS restricted triclinic, as flowarrest's)
//   c_vir[1] .. c_vir[6]      `compute pressure NULL virial`: the contact stress, xx yy zz xy
//                             xz yz, compression positive, without the kinetic part (as
//                             flowarrest's sigma)
//   v_phi                     the solid volume fraction
//   v_z                       Z: the sum of `compute contact/atom` over the atoms, over N
// Other columns are allowed and ignored.
//
// The cell's strain rate is not in a log: each row's velocity gradient L = Hdot H^-1 is the
// finite difference over the interval from the previous row, Hdot = (H1 - H0)/(t1 - t0) with
// H at the interval's midpoint, (H0 + H1)/2 (exact for simple shear at a constant rate); the
// first row takes the first interval's. An interval in which the box flipped (a tilt changed
// by more than half its box length) says nothing about the rate, and the row that ends it is
// left out. Not in a log either, and left zero: the fabric, kinetic and potential energies,
// and the contact counts (Z is given).
#include <array>

#include "engine/lammps_log.h"
#include "engine/observables.h"

namespace flowarrest {

inline constexpr std::array<const char*, 16> kThermoSampleColumns = {
    "Step",     "Time",     "Lx",       "Ly",       "Lz",       "Xy",       "Xz",    "Yz",
    "c_vir[1]", "c_vir[2]", "c_vir[3]", "c_vir[4]", "c_vir[5]", "c_vir[6]", "v_phi", "v_z"};

// The observables not in a log, which are left zero in every sample.
inline constexpr std::array<const char*, 7> kObservablesNotInThermo = {
    "ac", "Axx", "Ayy", "Azz", "Axy", "Axz", "Ayz"};

struct ThermoSamples {
  std::vector<Sample> samples;
  long flip_intervals = 0;  // rows left out because the box flipped since the previous one
};

// Throws LammpsLogError for a missing column, fewer than two rows, or a time that does not
// increase. Non-finite values (a diverged run) give non-finite samples, for the judge to
// call the run failed.
ThermoSamples thermo_samples(const ThermoTable& table);

}  // namespace flowarrest
