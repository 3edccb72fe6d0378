#include "engine/neighbor_list.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "engine/internal/cpu_clones.h"
#include "engine/internal/state_io.h"

namespace flowarrest {

namespace {

// Distinct cells within one step of c along an axis with n cells (fewer than three when the
// axis has fewer than three cells, so no cell is visited twice).
int neighbour_cells(int c, int n, int out[3]) {
  if (n == 1) {
    out[0] = 0;
    return 1;
  }
  if (n == 2) {
    out[0] = 0;
    out[1] = 1;
    return 2;
  }
  out[0] = (c + n - 1) % n;
  out[1] = c;
  out[2] = (c + 1) % n;
  return 3;
}

// The nearest integer to a difference of two reduced coordinates in [0, 1), which lies in
// (-1, 1): what std::nearbyint gives there (a tie at +-0.5 goes to 0), by two comparisons
// instead of a library call (the baseline x86-64 has no rounding instruction).
inline int nearest_image(double ds) { return (ds > 0.5) - (ds < -0.5); }

// Resizes v to n, growing its storage by an eighth more than it needs when it must grow. The
// list grows a little at a time while a packing starts to flow: an exact fit would be given
// back and mapped afresh (a page fault on every page) at nearly every build, and the vector's
// own growth, a doubling, would hold up to twice the memory.
template <class T>
void resize_with_room(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n + n / 8);
  v.resize(n);
}

int bin_of(double s, int n) {
  int b = static_cast<int>(s * n);
  return std::clamp(b, 0, n - 1);
}

}  // namespace

std::array<Vec3, 27> NeighborList::image_shifts(const TriclinicBox& box) {
  std::array<Vec3, 27> shifts;
  for (int nz = -1; nz <= 1; ++nz)
    for (int ny = -1; ny <= 1; ++ny)
      for (int nx = -1; nx <= 1; ++nx) shifts[image_code(nx, ny, nz)] = box.lattice_vector(nx, ny, nz);
  return shifts;
}

void NeighborList::build(Particles& p, const TriclinicBox& box) {
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  range_ = 2 * rmax + skin_;
  const double width = box.min_width();
  if (!(width >= 2 * range_)) {
    throw CellTooSmallError(fmt::format(
        "cell too small: its thinnest width {:.6g} is less than {:.6g} = twice the interaction "
        "range {:.6g} (largest diameter + skin)",
        width, 2 * range_, range_));
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 shift = box.wrap_shift(Vec3(p.x[i], p.y[i], p.z[i]));
    if (shift.squaredNorm() != 0) {
      p.x[i] -= shift[0];
      p.y[i] -= shift[1];
      p.z[i] -= shift[2];
    }
  }
  bin_particles(p, box);
  sort_by_cell(p);
  scatter_candidate_history(shear_);
  drop_candidates();
  old_offsets_.swap(offsets_);
  old_neighbors_.swap(neighbors_);
  old_shear_.swap(shear_);
  find_pairs(p, box);
  carry_history();
  x0_ = p.x;
  y0_ = p.y;
  z0_ = p.z;
  box0_ = box;
  ++builds_;
  select_candidates(p, box);
}

void NeighborList::bin_particles(const Particles& p, const TriclinicBox& box) {
  const Vec3 w = box.perpendicular_widths();
  // Cells at least range_ wide. Their number is bounded (by halving the most divided axis),
  // so that a cell blown up by a diverging barostat cannot overflow the counts or exhaust
  // memory; no real run comes near the bound (it is reached below phi ~ 0.004).
  std::array<double, 3> cells;
  const double max_cells = std::max(double(1 << 21), 64.0 * static_cast<double>(p.size()));
  for (int k = 0; k < 3; ++k) {
    cells[k] = std::max(1.0, std::floor(w[k] / range_));
    // A width whose reciprocal underflowed (a cell 1e300 long) is infinite, which halving
    // never brings down.
    if (!std::isfinite(cells[k])) cells[k] = max_cells;
  }
  while (cells[0] * cells[1] * cells[2] > max_cells) {
    double& most = *std::max_element(cells.begin(), cells.end());
    most = std::max(1.0, std::floor(most / 2));
  }
  for (int k = 0; k < 3; ++k) ncell_[k] = static_cast<int>(cells[k]);
  const std::size_t n = p.size();
  sx_.resize(n);
  sy_.resize(n);
  sz_.resize(n);
  cell_of_.resize(n);
  const int total = ncell_[0] * ncell_[1] * ncell_[2];
  cell_start_.assign(total + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 s = box.to_reduced(Vec3(p.x[i], p.y[i], p.z[i]));
    sx_[i] = s[0];
    sy_[i] = s[1];
    sz_[i] = s[2];
    const int c = bin_of(s[0], ncell_[0]) +
                  ncell_[0] * (bin_of(s[1], ncell_[1]) + ncell_[1] * bin_of(s[2], ncell_[2]));
    cell_of_[i] = c;
    ++cell_start_[c + 1];
  }
  for (int c = 0; c < total; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(n);  // the particles cell after cell, which sort_by_cell makes their order
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order_[fill[cell_of_[i]]++] = static_cast<int>(i);
}

// The cell list's order, cell after cell, becomes the particles' order: neighbours then sit
// close in memory, instead of the particles' order drifting away from their positions as
// they move.
void NeighborList::sort_by_cell(Particles& p) {
  p.permute(order_);
  const std::size_t n = order_.size();
  scratch_.resize(n);
  for (auto* reduced : {&sx_, &sy_, &sz_}) {
    for (std::size_t i = 0; i < n; ++i) scratch_[i] = (*reduced)[static_cast<std::size_t>(order_[i])];
    reduced->swap(scratch_);
  }
  std::vector<int> cells(n);
  for (std::size_t i = 0; i < n; ++i) cells[i] = cell_of_[static_cast<std::size_t>(order_[i])];
  cell_of_.swap(cells);
}

void NeighborList::find_pairs(const Particles& p, const TriclinicBox& box) {
  const std::size_t n = p.size();
  const Mat3& h = box.h();
  offsets_.assign(1, 0);
  offsets_.reserve(n + 1);
  max_entries_ = 0;
  neighbors_.clear();
  images_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell_of_[i];
    const int cx = c % ncell_[0];
    const int cy = (c / ncell_[0]) % ncell_[1];
    const int cz = c / (ncell_[0] * ncell_[1]);
    int nbx[3], nby[3], nbz[3];
    const int mx = neighbour_cells(cx, ncell_[0], nbx);
    const int my = neighbour_cells(cy, ncell_[1], nby);
    const int mz = neighbour_cells(cz, ncell_[2], nbz);
    const double si[3] = {sx_[i], sy_[i], sz_[i]};
    const double reach = p.radius[i] + skin_;
    const auto test = [&](int j) {
      double ds[3] = {si[0] - sx_[j], si[1] - sy_[j], si[2] - sz_[j]};
      int img[3];
      for (int q = 0; q < 3; ++q) {
        img[q] = nearest_image(ds[q]);
        ds[q] -= img[q];
      }
      const double dx = h(0, 0) * ds[0] + h(0, 1) * ds[1] + h(0, 2) * ds[2];
      const double dy = h(1, 1) * ds[1] + h(1, 2) * ds[2];
      const double dz = h(2, 2) * ds[2];
      const double cut = reach + p.radius[j];
      if (dx * dx + dy * dy + dz * dz < cut * cut) {
        neighbors_.push_back(j);
        images_.push_back(static_cast<std::uint8_t>(image_code(img[0], img[1], img[2])));
      }
    };
    for (int a = 0; a < mz; ++a)
      for (int b = 0; b < my; ++b) {
        const int row = ncell_[0] * (nby[b] + ncell_[1] * nbz[a]);
        // Sorted, cell c holds the particles cell_start_[c] to cell_start_[c + 1] - 1: a run of
        // consecutive cells along x is one range of particles (three cells make one, or two
        // where the row wraps), and the half list's j > i start at once past i.
        for (int d = 0; d < mx;) {
          int e = d + 1;
          while (e < mx && nbx[e] == nbx[e - 1] + 1) ++e;
          const int last = cell_start_[row + nbx[e - 1] + 1];
          for (int j = std::max(cell_start_[row + nbx[d]], static_cast<int>(i) + 1); j < last; ++j) test(j);
          d = e;
        }
      }
    offsets_.push_back(static_cast<int>(neighbors_.size()));
    max_entries_ = std::max(max_entries_, offsets_.back() - offsets_[offsets_.size() - 2]);
  }
}

// The previous list is in the previous order: the pair (i, j) was (order_[i], order_[j]),
// listed under the smaller of the two. Listed the other way round, its separation and so its
// history change sign.
void NeighborList::carry_history() {
  resize_with_room(shear_, 3 * neighbors_.size());
  std::fill(shear_.begin(), shear_.end(), 0.0);
  if (old_offsets_.size() != offsets_.size()) return;  // first build or a new particle set
  const std::size_t n = offsets_.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    const int old_i = order_[i];
    for (int k = offsets_[i]; k < offsets_[i + 1]; ++k) {
      const int old_j = order_[static_cast<std::size_t>(neighbors_[k])];
      const int owner = std::min(old_i, old_j), other = std::max(old_i, old_j);
      const double sign = old_i < old_j ? 1.0 : -1.0;
      for (int q = old_offsets_[owner]; q < old_offsets_[owner + 1]; ++q) {
        if (old_neighbors_[q] != other) continue;
        for (int c = 0; c < 3; ++c) {
          shear_[3 * static_cast<std::size_t>(k) + c] = sign * old_shear_[3 * static_cast<std::size_t>(q) + c];
        }
        break;
      }
    }
  }
}

void NeighborList::scatter_candidate_history(std::vector<double>& history) const {
  for (std::size_t c = 0; c < num_candidates_; ++c) {
    std::copy_n(&candidate_shear_[3 * c], 3, &history[3 * static_cast<std::size_t>(candidates_[c])]);
  }
}

void NeighborList::drop_candidates() {
  num_candidates_ = 0;
  candidate_offsets_.clear();  // no particle has candidates until the next selection
}

namespace {
template <class... Vectors>
std::size_t capacity_bytes(const Vectors&... v) {
  return ((v.capacity() * sizeof(typename Vectors::value_type)) + ...);
}
}  // namespace

std::size_t NeighborList::memory_bytes() const {
  return capacity_bytes(offsets_, neighbors_, images_, shear_, old_offsets_, old_neighbors_, old_shear_, cell_of_,
                        cell_start_, sx_, sy_, sz_, order_, scratch_, x0_, y0_, z0_,
                        candidate_offsets_, candidates_, candidate_neighbors_, candidate_owners_,
                        candidate_images_, candidate_shear_, candidate_of_entry_, xc_, yc_, zc_);
}

void NeighborList::save(engine::internal::BinaryWriter& w) const {
  w.put(skin_);
  w.put(range_);
  w.put(builds_);
  w.put_vector(offsets_);
  w.put_vector(neighbors_);
  w.put_vector(images_);
  std::vector<double> history = shear_;
  scatter_candidate_history(history);
  w.put_vector(history);
  w.put_vector(x0_);
  w.put_vector(y0_);
  w.put_vector(z0_);
  engine::internal::put_box(w, box0_);
  w.put(margin_);
  w.put(mean_selection_interval_);
}

void NeighborList::restore(engine::internal::BinaryReader& r) {
  skin_ = r.get<double>();
  range_ = r.get<double>();
  builds_ = r.get<long>();
  offsets_ = r.get_vector<int>();
  max_entries_ = 0;
  for (std::size_t i = 0; i + 1 < offsets_.size(); ++i) max_entries_ = std::max(max_entries_, offsets_[i + 1] - offsets_[i]);
  neighbors_ = r.get_vector<int>();
  images_ = r.get_vector<std::uint8_t>();
  shear_ = r.get_vector<double>();
  drop_candidates();  // until the next selection, every history is the entries'
  x0_ = r.get_vector<double>();
  y0_ = r.get_vector<double>();
  z0_ = r.get_vector<double>();
  box0_ = engine::internal::get_box(r);
  // The steps since the selection are not kept: the reselection that follows a restore
  // restarts them.
  margin_ = r.get<double>();
  mean_selection_interval_ = r.get<double>();
}

namespace {

// A particle's displacement since a reference state (a build or a selection), net of the
// cell's affine map F = H H_ref^-1 (upper triangular) since then: d = x - lo - F (x_ref - lo_ref).
class Drift {
 public:
  Drift(const TriclinicBox& box, const TriclinicBox& ref, const std::vector<double>& x0,
        const std::vector<double>& y0, const std::vector<double>& z0)
      : x0_(x0.data()), y0_(y0.data()), z0_(z0.data()) {
    const Mat3 f = box.h() * ref.h_inverse();
    strain_ = (f - Mat3::Identity()).norm();  // Frobenius >= spectral norm
    f00_ = f(0, 0), f01_ = f(0, 1), f02_ = f(0, 2), f11_ = f(1, 1), f12_ = f(1, 2), f22_ = f(2, 2);
    lo_ = box.lo();
    lo0_ = ref.lo();
  }
  double squared(std::size_t i, double x, double y, double z) const {
    const double rx = x0_[i] - lo0_[0], ry = y0_[i] - lo0_[1], rz = z0_[i] - lo0_[2];
    const double dx = x - lo_[0] - (f00_ * rx + f01_ * ry + f02_ * rz);
    const double dy = y - lo_[1] - (f11_ * ry + f12_ * rz);
    const double dz = z - lo_[2] - f22_ * rz;
    return dx * dx + dy * dy + dz * dz;
  }
  // The squared displacement beyond which a pair that was farther apart than its contact
  // distance plus shell at the reference could now touch: twice it (both particles), plus the
  // strain's stretch of the longest such separation, range (the largest diameter plus the
  // shell), reaches the shell. Negative when the strain alone reaches it.
  double squared_limit(double range, double shell) const {
    const double half = (shell - strain_ * range) / 2;
    return half >= 0 ? half * half : -1.0;
  }
  double strain() const { return strain_; }

 private:
  const double* __restrict x0_;
  const double* __restrict y0_;
  const double* __restrict z0_;
  double strain_, f00_, f01_, f02_, f11_, f12_, f22_;
  Vec3 lo_, lo0_;
};

// The squared displacement since the selection beyond which one of a particle's pairs that
// are not candidates could touch, from the smallest gap among them (surface to surface, at the
// selection): for a pair with gap g and separation r = g + r_i + r_j, the gap closes by at
// most |d_i| + |d_j| + strain r, so the pair cannot touch while each of its particles' |d| is
// below (g (1 - strain) - strain * largest diameter) / 2. Per particle, so that a selection is
// due only when a particle nears its own nearest non-candidate, not when the fastest of all
// has moved half the margin; with every gap equal to the margin it is the list's own criterion
// with the margin for the skin. Negative (always beyond) when the strain alone closes the gap.
struct GapLimit {
  double gap_factor, offset;  // the half limit is gap_factor * gap - offset
  GapLimit(double strain, double largest_diameter)
      : gap_factor((1 - strain) / 2), offset(strain * largest_diameter / 2) {}
  double squared(double gap) const {
    const double half = gap_factor * gap - offset;  // an infinite gap (no non-candidate) never closes
    return half >= 0 ? half * half : -1.0;
  }
};

// Whether any particle has moved farther than the build's limit since the build, or farther
// than its own selection limit since the selection. Only whether, not how far: an OR of
// comparisons vectorises where a running maximum would not.
struct Moved {
  bool beyond_build, beyond_selection;
};
FLOWARREST_CPU_CLONES Moved moved_beyond(const Particles& p, const Drift& since_build, double build_limit,
                                         const Drift& since_selection, const GapLimit& selection_limit,
                                         const double* __restrict gaps) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  int build = 0, selection = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    build |= since_build.squared(i, x[i], y[i], z[i]) > build_limit;
    selection |= since_selection.squared(i, x[i], y[i], z[i]) > selection_limit.squared(gaps[i]);
  }
  return {build != 0, selection != 0};
}

}  // namespace

bool NeighborList::update(Particles& p, const TriclinicBox& box) {
  ++updates_since_selection_;
  if (x0_.size() != p.size() || xc_.size() != p.size()) {
    build(p, box);
    return true;
  }
  const Drift since_build(box, box0_, x0_, y0_, z0_);
  const Drift since_selection(box, boxc_, xc_, yc_, zc_);
  const GapLimit selection_limit(since_selection.strain(), range_ - skin_);
  const Moved moved = moved_beyond(p, since_build, since_build.squared_limit(range_, skin_), since_selection,
                                   selection_limit, nearest_gap_.data());
  if (moved.beyond_build) {
    build(p, box);
    return true;
  }
  // A selection that lasts long is renewed, so that the margin can thin in a packing that
  // hardly moves (where the criterion alone would keep the first margin for good).
  const bool stale = updates_since_selection_ >= kRenewedSelection && margin_ > kMinMarginFraction * skin_;
  if (moved.beyond_selection || stale) {
    adapt_margin();
    select_candidates(p, box);
  }
  return false;
}

// Called by update() only, when its criterion asks for a selection: a selection asked for
// from outside (after a restore, or particles moved by hand) or made by a build says nothing of
// how fast the candidates age.
void NeighborList::adapt_margin() {
  constexpr double kWeight = 0.25;  // of the newest interval in the running mean
  mean_selection_interval_ += kWeight * (static_cast<double>(updates_since_selection_) - mean_selection_interval_);
  if (mean_selection_interval_ < kShortSelection && margin_ < kMaxMarginFraction * skin_) {
    margin_ = std::min(2 * margin_, kMaxMarginFraction * skin_);
    mean_selection_interval_ = kNeutralInterval;
  } else if (mean_selection_interval_ > kLongSelection && margin_ > kMinMarginFraction * skin_) {
    margin_ = std::max(margin_ / 2, kMinMarginFraction * skin_);
    mean_selection_interval_ = kNeutralInterval;
  }
}

// Every entry within the margin of touching becomes a candidate; every other entry's history
// is zeroed, as the force loop would zero it when it found the pair apart, and its gap counts
// towards its particles' nearest non-candidate.
void NeighborList::select_candidates(const Particles& p, const TriclinicBox& box) {
  const auto shifts = image_shifts(box);
  const std::size_t n = p.size();
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict rad = p.radius.data();
  scatter_candidate_history(shear_);
  // Every array is sized for all entries and only the first num_candidates_ are used, so
  // that a selection writes into storage it already has instead of clearing and refilling it.
  const std::size_t entries = neighbors_.size();
  candidate_offsets_.resize(n + 1);
  for (auto* v : {&candidates_, &candidate_of_entry_, &candidate_neighbors_, &candidate_owners_}) {
    resize_with_room(*v, entries);
  }
  resize_with_room(candidate_images_, entries);
  resize_with_room(candidate_shear_, 3 * entries);
  nearest_gap_.assign(n, std::numeric_limits<double>::infinity());
  int m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    candidate_offsets_[i] = m;
    for (int k = offsets_[i]; k < offsets_[i + 1]; ++k) {
      const int j = neighbors_[k];
      const Vec3& shift = shifts[images_[k]];
      const double delx = x[i] - x[j] - shift[0];
      const double dely = y[i] - y[j] - shift[1];
      const double delz = z[i] - z[j] - shift[2];
      const double cut = rad[i] + rad[j] + margin_;
      const bool near = delx * delx + dely * dely + delz * delz < cut * cut;
      double* history = &shear_[3 * static_cast<std::size_t>(k)];
      candidates_[m] = k;
      candidate_neighbors_[m] = j;
      candidate_owners_[m] = static_cast<int>(i);
      candidate_images_[m] = images_[k];
      std::copy_n(history, 3, &candidate_shear_[3 * static_cast<std::size_t>(m)]);
      candidate_of_entry_[k] = near ? m : -1;
      m += near;
      if (!near) {
        std::fill_n(history, 3, 0.0);
        const double gap = std::sqrt(delx * delx + dely * dely + delz * delz) - (rad[i] + rad[j]);
        nearest_gap_[i] = std::min(nearest_gap_[i], gap);
        nearest_gap_[j] = std::min(nearest_gap_[j], gap);
      }
    }
  }
  candidate_offsets_[n] = m;
  num_candidates_ = static_cast<std::size_t>(m);
  xc_ = p.x;
  yc_ = p.y;
  zc_ = p.z;
  boxc_ = box;
  ++selections_;
  updates_since_selection_ = 0;
}

}  // namespace flowarrest
