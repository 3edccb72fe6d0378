#pragma once
// The closed set of protocols a run can follow (ESPResSo style: a std::variant consumed with
// std::visit). A protocol decides how the cell moves; the contact law and the particle
// integrator are shared.
#include <array>
#include <string>
#include <utility>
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

// Which components of the cell move under stress control.
enum class CellDof {
  kVolumeAndShear,  // three tilts free; the diagonal moves as one isotropic dilation
  kAll,             // also each diagonal on its own (normal-stress differences stretch the cell)
};

// The internal stress that drives the cell.
enum class DriveStress {
  kContactAndKinetic,  // contact plus kinetic (peculiar) stress: stationary flow balances it
  // Contact stress only: the kinetic stress sum m v v is left out of sigma_drive, while the
  // MTK term (2K/3N) 1 stays. These equations are not Hamiltonian: the extended energy is not
  // conserved, even without damping and friction.
  kContact,
  // LAMMPS fix nph/sphere's: its pressure takes the kinetic tensor of compute temp/sphere,
  // which adds the spins' sum I w w to m v v, and its MTK term counts the rotational kinetic
  // energy in K. A spin carries no momentum, so this is not a stress; it is here so that a run
  // can match the paper's LAMMPS runs. Not Hamiltonian either.
  kContactKineticAndRotational,
};

// Constant applied pressure p_a and shear stress tau_a = stress_ratio p_a: the paper's
// Parrinello-Rahman / MTK cell dynamics with the reference cell reset every step
// (docs/equations-of-motion.md, section 1; the paper's appendix):
//   dP_g/dt = V (sigma_drive - sigma_a) + (2K/3N) 1,   dH/dt = (P_g/W_g) H,
//   dr/dt = v + L r,   dv/dt = f/m - (L + tr(L)/(3N)) v,   L = P_g/W_g,
// with P_g and H upper triangular and W_g = cell_mass N m d^2. Compression is positive;
// sigma_a = p_a 1 except sigma_a,xy = -tau_a, so that tau_a > 0 makes the xy tilt grow.
struct StressControlled {
  double pressure = 1e-4;   // p_a, in k_n/d (configs accept (0, 1])
  double stress_ratio = 0;  // tau_a / p_a
  CellDof cell_dof = CellDof::kVolumeAndShear;
  DriveStress drive_stress = DriveStress::kContactAndKinetic;
  double cell_mass = 4.84;  // c_W in W_g = c_W N m d^2 (the paper's omega_g = 2.2, squared);
                            // configs accept >= 1e-3

  double shear_stress() const { return stress_ratio * pressure; }
};

using Protocol = std::variant<FixedCell, RateControlledShear, StressControlled>;

std::string protocol_name(const Protocol& p);
// Each choice's name in a run config, the default first: one table for reading and writing.
inline constexpr std::array<std::pair<const char*, CellDof>, 2> kCellDofNames{
    {{"volume+shear", CellDof::kVolumeAndShear}, {"all", CellDof::kAll}}};
inline constexpr std::array<std::pair<const char*, DriveStress>, 3> kDriveStressNames{
    {{"contact+kinetic", DriveStress::kContactAndKinetic},
     {"contact", DriveStress::kContact},
     {"contact+kinetic+rotational", DriveStress::kContactKineticAndRotational}}};

std::string to_string(CellDof d);
std::string to_string(DriveStress d);

}  // namespace flowarrest
