#pragma once
// The closed set of protocols a run can follow (ESPResSo style: a std::variant consumed with
// std::visit). A protocol decides how the cell moves; the contact law and the particle
// integrator are shared.
#include <string>
#include <variant>

namespace flowarrest {

// Fixed cell: plain NVE velocity-Verlet (LAMMPS fix nve/sphere).
struct FixedCell {};

// Simple shear at constant volume: the xy tilt grows at shear_rate * ly per unit time
// (LAMMPS fix deform xy erate). Positions follow the cell affinely; velocities are peculiar
// and obey dv/dt = f/m - L v (SLLOD), exact for a cell whose Hdot is constant.
struct RateControlledShear {
  double shear_rate = 1e-3;  // engineering rate d(xy)/dt / ly, in units of sqrt(k_n/m)
};

using Protocol = std::variant<FixedCell, RateControlledShear>;

std::string protocol_name(const Protocol& p);

}  // namespace flowarrest
