#pragma once
// Simulation: one system of spheres in a periodic cell, advanced step by step under a
// protocol. Knows nothing of configs, files or campaigns.
#include "engine/box.h"
#include "engine/contact_forces.h"
#include "engine/contact_law.h"
#include "engine/neighbor_list.h"
#include "engine/particles.h"
#include "engine/protocol.h"
#include "engine/system_state.h"
#include "engine/internal/binary_io_fwd.h"

#include <optional>
#include <string>
#include <stdexcept>

namespace flowarrest {

// The dynamics produced a non-finite cell rate or cell: the run cannot go on. The state of the
// Simulation is then unspecified (it is partway through a step).
class DivergedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SimulationParams {
  ContactParams contact;
  double dt = 0.02 * collision_time(ContactParams{});  // time step (default 0.02 t_c)
  double skin = 0.2;                                   // neighbour-list skin, in units of d
  Protocol protocol = FixedCell{};
};

// The terms of the stress-controlled extended-system energy, which is conserved without
// damping and friction: kinetic + rotational + potential + cell_kinetic + p_a V - applied_work.
struct ExtendedEnergy {
  double kinetic = 0, rotational = 0, potential = 0;
  double cell_kinetic = 0;  // W_g |L|^2 / 2 over the free components
  double pressure_volume = 0;
  double applied_work = 0;  // work of the applied shear stress, the integral of tau_a V L_xy
  double total() const {
    return kinetic + rotational + potential + cell_kinetic + pressure_volume - applied_work;
  }
};

class Simulation {
 public:
  // Throws std::invalid_argument on a non-physical parameter and CellTooSmallError when the
  // cell cannot hold the interaction range.
  Simulation(Particles particles, TriclinicBox box, SimulationParams params);

  // Advances one step. With tally, the force call also sums contact observables into
  // last_tally(); the tally level changes only the observables, never the trajectory. Throws
  // CellTooSmallError when the cell has become too thin and DivergedError when the cell's rate
  // or the cell itself becomes non-finite (or degenerate).
  void step(bool tally = false);
  void run(long steps);

  const Particles& particles() const {
    store_forces();
    return p_;
  }
  // For tests and set-up; call refresh() after (the step's kicks read the forces of the last
  // force call, not the columns).
  Particles& mutable_particles() {
    store_forces();
    kinetic_.reset();
    return p_;
  }
  const TriclinicBox& box() const { return box_; }
  const SimulationParams& params() const { return params_; }
  const NeighborList& neighbor_list() const { return list_; }
  // Recomputes forces and the full tally from the current state without advancing the
  // history (as the set-up force call does): the history of pairs that no longer overlap is
  // still reset, and a history beyond the Coulomb cap is rescaled onto it.
  void refresh();

  // Stress control only (std::logic_error otherwise): the applied pressure and tau_a/p_a from
  // the next step on, for runs whose stress changes by stages.
  void set_applied_stress(double pressure, double stress_ratio);

  long step_count() const { return step_; }
  double time() const { return step_ * params_.dt; }
  long flips() const { return flips_; }
  // Integral of the strain rate gdot = sqrt(D : D / 2) over the run.
  double accumulated_strain() const { return strain_; }
  const ContactTally& last_tally() const { return tally_; }
  // Memory the simulation holds for its particles, neighbour list and contact batch.
  std::size_t memory_bytes() const { return p_.memory_bytes() + list_.memory_bytes() + forces_.memory_bytes(); }
  // Velocity gradient of the cell, L = Hdot H^-1.
  Mat3 velocity_gradient() const;
  // Needs a full tally (after step(true) or refresh()) for the potential energy.
  ExtendedEnergy extended_energy() const;
  // Negates every velocity, spin and the cell's rate, for time-reversal checks.
  void reverse_motion();

  // The dynamical state (particles, cell, contact history, counters), for checkpoints: a
  // simulation built from the same config and restored continues bit for bit as the saved one.
  void save(engine::internal::BinaryWriter& w) const;
  void restore(engine::internal::BinaryReader& r);
  // The particles and cell of save()'s bytes: what a run that continues them is built from,
  // before restore_as_new_run(). Throws TruncatedData on bytes that are not a saved state.
  static SystemState saved_system(const std::string& saved);
  // Continues save()'s bytes as the start of a new run: the dynamical state goes on bit for bit
  // (under this simulation's own protocol), while the run's counters (step, time, strain,
  // flips, applied work, neighbour-list builds) start again from zero. A cell's momentum is kept
  // under stress control and dropped otherwise, where the protocol sets the cell's motion.
  void restore_as_new_run(const std::string& saved);

 private:
  void kick_cell();
  Mat3 barostat_kinetic_tensor(const StressControlled& s) const;
  // Half a step of the particles' velocity equations at fixed forces: the streaming term
  // dv/dt = -A v (an exact scaling) and the force kick, scaling first on the way into the
  // step and last on the way out, in one pass over the particles.
  enum class HalfKick { kScaleThenKick, kKickThenScale };
  void kick_particles(HalfKick order);
  std::optional<Mat3> velocity_scaling() const;  // exp(-A dt/2), or none when A = 0
  // The cell's two half moves around the particles' drift, in one pass over the particles.
  void move_cell_and_drift();
  TriclinicBox moved_cell(double duration);  // accumulates the applied work
  void update_neighbors();
  void compute_forces(bool update_history, bool tally);
  // The last force call's forces into the particles' columns, once per call: the step reads
  // them from the force call's records, and only an observer needs the columns.
  void store_forces() const {
    if (forces_stored_) return;
    forces_.store_forces(p_);
    forces_stored_ = true;
  }
  double cell_mass() const;

  mutable Particles p_;  // mutable for its force columns alone (store_forces)
  mutable bool forces_stored_ = true;
  TriclinicBox box_;
  SimulationParams params_;
  NeighborList list_;
  ContactForces forces_;  // its batch is reused step to step
  ContactTally tally_;
  Mat3 cell_rate_ = Mat3::Zero();  // L = P_g / W_g under stress control
  // sum_i m_i v_i v_i, summed after the outgoing half kick (stress control) for the cell kicks
  // on either side of the step boundary; empty when the velocities changed otherwise.
  std::optional<Mat3> kinetic_;
  double applied_work_ = 0;
  double strain_ = 0;
  long step_ = 0;
  long flips_ = 0;
};

}  // namespace flowarrest
