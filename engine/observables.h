#pragma once
// Observables of one sample, from the state and the contact tally of the latest force call
// (docs/observables.md gives the definitions).
#include "engine/simulation.h"
#include "engine/vec3.h"

namespace flowarrest {

struct Sample {
  long step = 0;
  double time = 0;
  double volume = 0;
  double phi = 0;                  // solid volume fraction
  Mat3 stress = Mat3::Zero();      // contact stress, symmetrized, compression positive
  double pressure = 0;             // tr(stress)/3
  double shear_stress = 0;         // sqrt(tau_D : tau_D / 2)
  double stress_ratio = 0;         // shear_stress / pressure (0 when pressure <= 0)
  long contacts = 0;               // pairs with non-zero normal force
  long sliding = 0;                // contacts at the Coulomb cap
  double coordination = 0;         // Z = 2 contacts / N, rattlers included
  Mat3 fabric = Mat3::Zero();      // A^c = 15/2 (<n n> - I/3)
  double fabric_anisotropy = 0;    // a^c = sqrt(A^c : A^c / 2)
  double kinetic_translational = 0;
  double kinetic_rotational = 0;
  double potential = 0;            // elastic energy stored in the contacts
  Mat3 velocity_gradient = Mat3::Zero();  // L = Hdot H^-1 of the cell
  double strain_rate = 0;                 // gdot = sqrt(D : D / 2), D = sym(L)
  double inertial_number = 0;             // gdot d sqrt(rho / p), rho = 6/pi (0 when p <= 0)
  double cell_kinetic = 0;                // stress control: kinetic energy of the cell
  double applied_work = 0;                // stress control: work of the applied shear stress
  double lx = 0, ly = 0, lz = 0, xy = 0, xz = 0, yz = 0;
  long flips = 0;
  long neighbor_builds = 0;
};

// Uses sim.last_tally(), so call it right after a step(true) or refresh().
Sample take_sample(const Simulation& sim);

// sqrt(A : A / 2) of the deviatoric part of a symmetric tensor.
double deviatoric_magnitude(const Mat3& a);

// I = gdot d sqrt(rho / p) with rho = kUnitDensity (particles.h): a sphere of diameter d has
// mass 1.
double inertial_number(double strain_rate, double pressure);

}  // namespace flowarrest
