#pragma once
// NeighborList: a half Verlet list with skin, built from a cell list over reduced
// coordinates, that also owns the per-pair contact history.
//
// Each entry (i, j) with j > i stores the periodic image of j it refers to, as a code for the
// lattice shift n in {-1,0,1}^3: the separation is x_i - x_j - H n. Storing the image, rather
// than searching for it every step, keeps the pair loop free of rounding and branches, and it
// stays valid while the cell deforms because positions move with the cell between builds.
//
// Rebuild criterion: every pair that can touch before the next build is in the list if
//     2 max_i |d_i| + ||F - 1|| r_list <= skin,
// where d_i is particle i's displacement since the build net of the cell's affine map
// F = H H_build^-1, and r_list = d_max + skin is the list range. So the criterion counts the
// cell's deformation as well as the particles' motion.
//
// Each build also sorts the particles into cell order (Particles::permute), so that neighbours
// are close in memory: particle indices change at every build; labels (Particles::id) do not.
//
// Contact candidates, a second, thinner shell inside the list: the entries whose pair was
// within candidate_margin() of touching when they were selected, in list order. The force
// loop tests only these: in the bench/ packings about 1.1 candidates a touching pair, against
// 1.7 (sheared) to 2.1 (jammed) entries. They are reselected
// from the list, without the cell search, when a pair that is not a candidate could touch:
// each particle's displacement since the selection is held against its own nearest
// non-candidate, the smallest gap among its entries that are not candidates (at least the
// margin), with the cell's deformation counted as in the rebuild criterion. A per-particle
// test lets a selection last while the fastest particle has nothing near it, so that a
// thinner margin pays. Every other entry's history is zero (its pair cannot touch before the
// next selection). The candidates change only which pairs are tested, never a force or a
// history, so they are not saved in a checkpoint (their margin is, so that a resumed run goes
// on selecting as the first would have).
//
// Contact history (the tangential spring) belongs to each entry. A candidate's is stored with
// the candidates, in their order, so that the force loop reads and writes it in one stream; it
// goes back to the entries' storage at the next selection or build. The history is carried
// across rebuilds by matching the pair through the permutation; flips change only the basis
// of the lattice, so the history, being a Cartesian vector of the pair, passes through
// unchanged.
#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/box.h"
#include "engine/particles.h"
#include "engine/internal/binary_io_fwd.h"

namespace flowarrest {

class CellTooSmallError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class NeighborList {
 public:
  // The candidates' margin starts at this fraction of the skin and adapts to how long the
  // selections last (in steps, that is update() calls), as a running mean over the last few
  // selections that the criterion asked for. A build's selection ends an interval early for
  // reasons of its own and does not count; a selection that lasts kRenewedSelection steps is
  // renewed, and counts. The margin doubles when the mean falls below kShortSelection, since a
  // thin margin then costs a selection every few steps, and halves above kLongSelection, since
  // candidates that will not touch for that long only cost the force loop; it stays within
  // [kMinMarginFraction, kMaxMarginFraction] of the skin. It changes which pairs are tested,
  // never a result. Tuned on the bench/ systems, alternating in one process: a fixed sixteenth
  // beat an eighth and a thirty-second under shear (selections every 14 to 20 steps), and a
  // thirty-second beat both in a jammed packing (selections every few hundred steps).
  static constexpr double kCandidateMarginFraction = 0.0625;
  static constexpr double kMinMarginFraction = 1.0 / 64, kMaxMarginFraction = 0.25;
  static constexpr double kShortSelection = 10, kLongSelection = 40;
  static constexpr long kRenewedSelection = 200;  // steps after which a selection is renewed anyway

  explicit NeighborList(double skin = 0.2) : skin_(skin), margin_(skin * kCandidateMarginFraction) {}

  // Wraps every particle into the primary cell (points already inside are untouched), sorts
  // the particles into cell order, then lists all pairs closer than r_i + r_j + skin and
  // carries their history over, and selects the candidates.
  // Throws CellTooSmallError when the cell is thinner than twice the list range.
  void build(Particles& p, const TriclinicBox& box);
  // After the particles or the cell moved: rebuilds the list if a pair outside it could now
  // touch, else reselects the candidates if a pair outside them could. Returns whether it
  // rebuilt. One pass over the particles measures both.
  bool update(Particles& p, const TriclinicBox& box);
  // Reselects the candidates from the current positions (after a restore, or after the
  // particles were changed by hand).
  void select_candidates(const Particles& p, const TriclinicBox& box);

  std::size_t num_particles() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  std::size_t num_pairs() const { return neighbors_.size(); }
  int begin(std::size_t i) const { return offsets_[i]; }
  int end(std::size_t i) const { return offsets_[i + 1]; }
  int neighbor(int k) const { return neighbors_[k]; }
  int max_entries() const { return max_entries_; }  // the most entries any particle has
  int image(int k) const { return images_[k]; }
  // Particle i's candidates are the entries candidate(c) for c in [candidates_begin(i), candidates_end(i)).
  int candidates_begin(std::size_t i) const { return candidate_offsets_[i]; }
  int candidates_end(std::size_t i) const { return candidate_offsets_[i + 1]; }
  int candidate(int c) const { return candidates_[c]; }
  // The candidate's neighbor(candidate(c)) and image(candidate(c)), stored with it.
  int candidate_owner(int c) const { return candidate_owners_[c]; }  // the i of its entry
  std::size_t num_candidates() const { return num_candidates_; }
  // The candidates' columns, for loops that gather from them (at least num_candidates() long).
  // The images are ints, like the indices beside them, so that a loop over lanes vectorises
  // its lookups in the image shifts.
  const std::vector<int>& candidate_owners() const { return candidate_owners_; }
  const std::vector<int>& candidate_neighbors() const { return candidate_neighbors_; }
  const std::vector<int>& candidate_images() const { return candidate_images_; }
  double candidate_margin() const { return margin_; }
  long candidate_selections() const { return selections_; }
  // Entry k's history (3 numbers), wherever it is kept.
  double* shear(int k) { return const_cast<double*>(std::as_const(*this).shear(k)); }
  const double* shear(int k) const {
    const bool selected = !candidate_offsets_.empty();  // emptied whenever the candidates are dropped
    const int c = selected ? candidate_of_entry_[static_cast<std::size_t>(k)] : -1;
    return c >= 0 ? candidate_shear(c) : &shear_[3 * static_cast<std::size_t>(k)];
  }
  // Candidate c's history: the same numbers as shear(candidate(c)), stored in candidate order.
  double* candidate_shear(int c) { return &candidate_shear_[3 * static_cast<std::size_t>(c)]; }
  const double* candidate_shear(int c) const { return &candidate_shear_[3 * static_cast<std::size_t>(c)]; }
  // Lattice shift H n for each image code, to subtract from x_i - x_j.
  static std::array<Vec3, 27> image_shifts(const TriclinicBox& box);
  static int image_code(int nx, int ny, int nz) { return (nx + 1) + 3 * (ny + 1) + 9 * (nz + 1); }

  double skin() const { return skin_; }
  std::size_t memory_bytes() const;  // allocated capacity of the list, its history and the cell list
  double list_range() const { return range_; }
  long builds() const { return builds_; }
  // A run continued as a new one counts its own builds (Simulation::restore_as_new_run).
  void restart_build_count() { builds_ = 0; }

  // Everything the next steps depend on, for bit-identical checkpoints.
  void save(engine::internal::BinaryWriter& w) const;
  void restore(engine::internal::BinaryReader& r);

 private:
  void bin_particles(const Particles& p, const TriclinicBox& box);
  void sort_by_cell(Particles& p);
  void find_pairs(const Particles& p, const TriclinicBox& box);  // needs the particles sorted
  void carry_history();
  // The candidates' history written into `history`, the entries' storage or a copy of it.
  void scatter_candidate_history(std::vector<double>& history) const;
  void drop_candidates();  // after their history went back to the entries
  void adapt_margin();      // before a selection that update()'s criterion asked for

  double skin_;
  double margin_;
  double range_ = 0;  // largest diameter + skin
  long builds_ = 0;
  long selections_ = 0;
  long updates_since_selection_ = 0;
  // Running mean of the criterion's selection intervals; it starts, and restarts after each
  // change of the margin, between the two limits.
  double mean_selection_interval_ = kNeutralInterval;
  static constexpr double kNeutralInterval = 20;

  std::vector<int> offsets_, neighbors_;
  int max_entries_ = 0;
  std::vector<std::uint8_t> images_;
  std::vector<double> shear_;
  // The previous build, kept to carry the history over.
  std::vector<int> old_offsets_, old_neighbors_;
  std::vector<double> old_shear_;

  // Cell list over reduced coordinates.
  std::array<int, 3> ncell_{1, 1, 1};
  // Sorted, cell c holds the particles cell_start_[c] to cell_start_[c + 1] - 1.
  std::vector<int> cell_of_, cell_start_;
  std::vector<double> sx_, sy_, sz_;
  std::vector<int> order_;        // this build's sort: new index -> index before it
  std::vector<double> scratch_;

  // State at the last build, for the rebuild criterion.
  std::vector<double> x0_, y0_, z0_;
  TriclinicBox box0_;

  std::vector<int> candidate_offsets_, candidates_, candidate_neighbors_, candidate_owners_;
  std::vector<int> candidate_images_;
  std::vector<double> candidate_shear_;  // the candidates' history; their entries' in shear_ is stale
  std::vector<int> candidate_of_entry_;  // per entry: its candidate, or -1
  std::size_t num_candidates_ = 0;       // the arrays above hold more, left from earlier selections
  // State at the last selection, for its criterion: positions, and per particle the smallest
  // gap (surface to surface) to a partner in an entry that is not a candidate.
  std::vector<double> xc_, yc_, zc_, nearest_gap_;
  TriclinicBox boxc_;
};

}  // namespace flowarrest
