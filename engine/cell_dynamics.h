#pragma once
// Pieces of the stress-controlled cell dynamics (see StressControlled in protocol.h) that do
// not need the rest of the simulation: the applied stress, the projection onto the cell's
// free components, and the exponential that moves upper-triangular cells exactly.
#include "engine/particles.h"
#include "engine/protocol.h"
#include "engine/vec3.h"

namespace flowarrest {

// sigma_a: p_a on the diagonal, -tau_a on xy and yx (compression positive).
Mat3 applied_stress(const StressControlled& s);

// Keeps the components the cell can move: the upper triangle, and with kVolumeAndShear a
// diagonal replaced by its mean (one isotropic dilation).
Mat3 project_onto_cell_dof(const Mat3& m, CellDof dof);

// exp(a) for an upper-triangular a, by scaling and squaring of the Taylor series. The result
// is upper triangular, and exp(a) exp(-a) = 1 to rounding, which keeps the splitting
// time-reversible. A non-finite a gives a matrix of NaN.
Mat3 upper_triangular_exp(const Mat3& a);

// sum_i m_i v_i v_i: the kinetic stress times the volume.
Mat3 kinetic_stress_volume(const Particles& p);
// sum_i I_i w_i w_i^T: the rotational counterpart, which LAMMPS's temp/sphere adds to the
// kinetic tensor.
Mat3 rotational_kinetic_tensor(const Particles& p);


// sqrt(D : D / 2) with D the symmetric part of L: the paper's strain rate (half the
// engineering rate in simple shear).
double strain_rate_magnitude(const Mat3& velocity_gradient);

}  // namespace flowarrest
