#pragma once
// Simulation: one system of spheres in a periodic cell, advanced step by step under a
// protocol. Knows nothing of configs, files or campaigns.
#include "engine/box.h"
#include "engine/contact_forces.h"
#include "engine/contact_law.h"
#include "engine/neighbor_list.h"
#include "engine/particles.h"
#include "engine/protocol.h"

namespace flowarrest {

struct SimulationParams {
  ContactParams contact;
  double dt = 0.02 * collision_time(ContactParams{});  // time step (default 0.02 t_c)
  double skin = 0.2;             // neighbour-list skin, in units of d
  Protocol protocol = FixedCell{};
};

class Simulation {
 public:
  // Throws std::invalid_argument on a non-physical parameter and CellTooSmallError when the
  // cell cannot hold the interaction range.
  Simulation(Particles particles, TriclinicBox box, SimulationParams params);

  // Advances one step. With tally, the force call also sums contact observables into
  // last_tally().
  void step(bool tally = false);
  void run(long steps);

  const Particles& particles() const { return p_; }
  Particles& mutable_particles() { return p_; }  // for tests and set-up; call refresh() after
  const TriclinicBox& box() const { return box_; }
  const SimulationParams& params() const { return params_; }
  const NeighborList& neighbor_list() const { return list_; }
  // Recomputes forces from the current state without touching the history (as at set-up).
  void refresh();

  long step_count() const { return step_; }
  double time() const { return step_ * params_.dt; }
  long flips() const { return flips_; }
  const ContactTally& last_tally() const { return tally_; }
  // Velocity gradient of the cell, Hdot H^-1.
  Mat3 velocity_gradient() const;

 private:
  void half_kick(bool before_drift);
  void drift();
  void move_cell(double duration);
  void update_neighbors();
  void compute_forces(bool update_history, bool tally);

  Particles p_;
  TriclinicBox box_;
  SimulationParams params_;
  NeighborList list_;
  ContactTally tally_;
  long step_ = 0;
  long flips_ = 0;
};

}  // namespace flowarrest
