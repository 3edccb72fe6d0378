#include "engine/simulation.h"

#include <cmath>
#include <stdexcept>

#include "engine/cell_dynamics.h"
#include "engine/internal/contact_batch.h"
#include "engine/internal/cpu_clones.h"
#include "engine/internal/state_io.h"

namespace flowarrest {

namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// v <- E v for an upper-triangular E (the exponential of an upper-triangular rate).
inline void scale_upper(const Mat3& e, double& vx, double& vy, double& vz) {
  const double x = e(0, 0) * vx + e(0, 1) * vy + e(0, 2) * vz;
  const double y = e(1, 1) * vy + e(1, 2) * vz;
  vz = e(2, 2) * vz;
  vx = x;
  vy = y;
}

// x <- lo + F (x - lo) for an upper-triangular F.
inline void follow_upper(const Mat3& f, const Vec3& lo, double& x, double& y, double& z) {
  const double rx = x - lo[0], ry = y - lo[1], rz = z - lo[2];
  x = lo[0] + (f(0, 0) * rx + f(0, 1) * ry + f(0, 2) * rz);
  y = lo[1] + (f(1, 1) * ry + f(1, 2) * rz);
  z = lo[2] + f(2, 2) * rz;
}

// v <- last (v + dtf f / m) after v <- first v, and w <- w + dtfrotate t / (r^2 m).
FLOWARREST_CPU_CLONES void kick(Particles& p, const engine::internal::ForceRecord* forces, double dtf,
                                double dtfrotate, const Mat3& first, const Mat3& last) {
  const std::size_t n = p.size();
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict wx = p.wx.data();
  double* __restrict wy = p.wy.data();
  double* __restrict wz = p.wz.data();
  const engine::internal::ForceRecord* __restrict f = forces;
  const double* __restrict mass = p.mass.data();
  const double* __restrict radius = p.radius.data();
#pragma GCC ivdep
  for (std::size_t i = 0; i < n; ++i) {
    double x = vx[i], y = vy[i], z = vz[i];
    scale_upper(first, x, y, z);
    const double dtfm = dtf / mass[i];
    x += dtfm * f[i].fx;
    y += dtfm * f[i].fy;
    z += dtfm * f[i].fz;
    scale_upper(last, x, y, z);
    vx[i] = x;
    vy[i] = y;
    vz[i] = z;
    const double dtirotate = dtfrotate / (radius[i] * radius[i] * mass[i]);
    wx[i] += dtirotate * f[i].tx;
    wy[i] += dtirotate * f[i].ty;
    wz[i] += dtirotate * f[i].tz;
  }
}

// x <- lo2 + F2 (lo1 + F1 (x - lo1) + dtv v - lo2), or x + dtv v when the cell does not move.
FLOWARREST_CPU_CLONES void drift(Particles& p, double dtv, bool moves, const Mat3& f1, const Vec3& lo1, const Mat3& f2,
                                 const Vec3& lo2) {
  const std::size_t n = p.size();
  double* __restrict px = p.x.data();
  double* __restrict py = p.y.data();
  double* __restrict pz = p.z.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  if (!moves) {
#pragma GCC ivdep
    for (std::size_t i = 0; i < n; ++i) {
      px[i] += dtv * vx[i];
      py[i] += dtv * vy[i];
      pz[i] += dtv * vz[i];
    }
    return;
  }
#pragma GCC ivdep
  for (std::size_t i = 0; i < n; ++i) {
    double x = px[i], y = py[i], z = pz[i];
    follow_upper(f1, lo1, x, y, z);
    x += dtv * vx[i];
    y += dtv * vy[i];
    z += dtv * vz[i];
    follow_upper(f2, lo2, x, y, z);
    px[i] = x;
    py[i] = y;
    pz[i] = z;
  }
}

}  // namespace

std::string protocol_name(const Protocol& p) {
  return std::visit(Overloaded{[](const FixedCell&) { return std::string("nve"); },
                               [](const RateControlledShear&) { return std::string("shear_rate"); },
                               [](const StressControlled&) { return std::string("stress"); }},
                    p);
}

namespace {
template <class T, std::size_t N>
std::string name_in(const std::array<std::pair<const char*, T>, N>& names, T value) {
  for (const auto& [name, v] : names) {
    if (v == value) return name;
  }
  return names.front().first;  // unreachable: every value of the enum is in its table
}
}  // namespace

std::string to_string(CellDof d) { return name_in(kCellDofNames, d); }
std::string to_string(DriveStress d) { return name_in(kDriveStressNames, d); }

Simulation::Simulation(Particles particles, TriclinicBox box, SimulationParams params)
    : p_(std::move(particles)), box_(box), params_(params), list_(params.skin) {
  if (p_.size() < 2) throw std::invalid_argument("need at least 2 particles");
  if (!(params_.dt > 0)) throw std::invalid_argument("dt must be positive");
  if (!(params_.skin > 0)) throw std::invalid_argument("skin must be positive");
  list_.build(p_, box_);
  compute_forces(/*update_history=*/false, /*tally=*/true);
}

double Simulation::cell_mass() const {
  const auto* s = std::get_if<StressControlled>(&params_.protocol);
  return s ? s->cell_mass * static_cast<double>(p_.size()) : 0.0;
}

Mat3 Simulation::velocity_gradient() const {
  return std::visit(Overloaded{[](const FixedCell&) -> Mat3 { return Mat3::Zero(); },
                               [&](const RateControlledShear& s) -> Mat3 {
                                 Mat3 hdot = Mat3::Zero();
                                 hdot(0, 1) = s.shear_rate * box_.ly();
                                 return hdot * box_.h_inverse();
                               },
                               [&](const StressControlled&) -> Mat3 { return cell_rate_; }},
                    params_.protocol);
}

void Simulation::refresh() {
  list_.select_candidates(p_, box_);  // the particles may have been moved by hand
  compute_forces(false, true);
}

void Simulation::compute_forces(bool update_history, bool tally) {
  ForceCall call{&params_.contact, params_.dt, update_history, velocity_gradient()};
  // The barostat needs the virial every step.
  const bool stress = std::holds_alternative<StressControlled>(params_.protocol);
  const TallyLevel level =
      tally ? TallyLevel::kFull : (stress ? TallyLevel::kVirial : TallyLevel::kNone);
  forces_.compute_records(p_, box_, list_, call, &tally_, level);
  forces_stored_ = false;
}

// Half a step of dP_g/dt = V (sigma_drive - sigma_a) + (2K/3N) 1 on the free components.
void Simulation::kick_cell() {
  const auto* s = std::get_if<StressControlled>(&params_.protocol);
  if (!s) return;
  const double n = static_cast<double>(p_.size());
  Mat3 force = (tally_.virial + tally_.virial.transpose()) / 2 - box_.volume() * applied_stress(*s);
  // The MTK term (2K/3N) 1 belongs to the equations of motion in every mode; only the kinetic
  // stress is left out of a contact-only drive.
  if (!kinetic_) kinetic_ = barostat_kinetic_tensor(*s);
  const Mat3& kinetic = *kinetic_;
  const Mat3 mtk = kinetic.trace() / (3 * n) * Mat3::Identity();
  if (s->drive_stress == DriveStress::kContact) {
    force += mtk;
  } else {
    force += kinetic + mtk;
  }
  cell_rate_ += 0.5 * params_.dt / cell_mass() * project_onto_cell_dof(force, s->cell_dof);
  if (!cell_rate_.allFinite()) {
    throw DivergedError(
        "the dynamics diverged: the cell's rate became non-finite (is cell_mass too small or the "
        "time step too long?)");
  }
}

// sum m v v, and in LAMMPS's mode the spins' sum I w w too (see DriveStress).
Mat3 Simulation::barostat_kinetic_tensor(const StressControlled& s) const {
  Mat3 k = kinetic_stress_volume(p_);
  if (s.drive_stress == DriveStress::kContactKineticAndRotational) k += rotational_kinetic_tensor(p_);
  return k;
}

// The streaming terms dv/dt = -A v: A = L (SLLOD) under rate control, and
// A = L + tr(L)/(3N) 1 (MTK) under stress control; their half-step flow is exp(-A dt/2).
std::optional<Mat3> Simulation::velocity_scaling() const {
  if (std::holds_alternative<FixedCell>(params_.protocol)) return std::nullopt;
  Mat3 a = velocity_gradient();
  if (std::holds_alternative<StressControlled>(params_.protocol)) {
    a += a.trace() / (3.0 * static_cast<double>(p_.size())) * Mat3::Identity();
  }
  if (a == Mat3::Zero()) return std::nullopt;
  return upper_triangular_exp(-0.5 * params_.dt * a);
}

void Simulation::kick_particles(HalfKick order) {
  // The kick's expressions are LAMMPS fix nve/sphere's, so that rounding matches. A missing
  // scaling is the identity, which is exact, so the loop has no branches and vectorises.
  const double dtf = 0.5 * params_.dt;
  const double dtfrotate = dtf / kInertiaFactor;
  const Mat3 scaling = velocity_scaling().value_or(Mat3::Identity());
  const Mat3 first = order == HalfKick::kScaleThenKick ? scaling : Mat3::Identity();
  const Mat3 last = order == HalfKick::kKickThenScale ? scaling : Mat3::Identity();
  kick(p_, forces_.force_records(), dtf, dtfrotate, first, last);
  // The cell kick after the outgoing half needs the kinetic tensor of these velocities (and
  // spins, in LAMMPS's mode); summed here in order (a sum that vectorised would round
  // differently from kinetic_stress_volume).
  const auto* stress = std::get_if<StressControlled>(&params_.protocol);
  if (order == HalfKick::kKickThenScale && stress) {
    kinetic_ = barostat_kinetic_tensor(*stress);
  } else {
    kinetic_.reset();
  }
}

TriclinicBox Simulation::moved_cell(double duration) {
  if (const auto* r = std::get_if<RateControlledShear>(&params_.protocol)) {
    Mat3 h = box_.h();
    h(0, 1) += r->shear_rate * box_.ly() * duration;  // exact tilt growth, no rounding drift
    return box_.with_matrix(h);
  }
  const auto* s = std::get_if<StressControlled>(&params_.protocol);
  if (!s || cell_rate_ == Mat3::Zero()) return box_;
  // The exact work of tau_a over the move: L is constant and V(t) = V0 e^{tr(L) t}, so
  // int tau_a L_xy V dt = tau_a L_xy V0 (e^{tr(L) duration} - 1) / tr(L).
  const double trace = cell_rate_.trace();
  const double volume_time = trace != 0 ? box_.volume() * std::expm1(trace * duration) / trace
                                        : box_.volume() * duration;
  applied_work_ += s->shear_stress() * cell_rate_(0, 1) * volume_time;
  const Mat3 h = upper_triangular_exp(duration * cell_rate_) * box_.h();
  if (!h.allFinite() || !(h.diagonal().minCoeff() > 0)) {
    throw DivergedError(
        "the dynamics diverged: the cell became non-finite or degenerate (is cell_mass too "
        "small or the time step too long?)");
  }
  return box_.with_matrix(h);
}

// Moving the cell by half a step on either side of the drift integrates dr/dt = v + L r
// exactly for constant v and L^2 = 0. Each particle follows the first half move
// (x -> lo + F (x - lo), F = H_new H_old^-1), drifts, and follows the second.
void Simulation::move_cell_and_drift() {
  const TriclinicBox start = box_;
  const TriclinicBox middle = moved_cell(0.5 * params_.dt);
  box_ = middle;
  const TriclinicBox end = moved_cell(0.5 * params_.dt);
  box_ = end;
  const bool moves = !(middle == start) || !(end == middle);
  const Mat3 f1 = middle.h() * start.h_inverse(), f2 = end.h() * middle.h_inverse();
  const Vec3 lo1 = start.lo(), lo2 = middle.lo();
  drift(p_, params_.dt, moves, f1, lo1, f2, lo2);
}

void Simulation::update_neighbors() {
  if (box_.needs_flip()) {
    TriclinicBox flipped;
    box_.flipped(&flipped);
    box_ = flipped;
    ++flips_;
    list_.build(p_, box_);  // image codes refer to the old basis
  } else {
    list_.update(p_, box_);
  }
}

void Simulation::step(bool tally) {
  // A palindrome of exact sub-flows, so the step is time-reversible (LAMMPS fix nh's order:
  // cell kick, velocity scaling, force kick, half cell move, drift, half cell move, and back).
  kick_cell();
  kick_particles(HalfKick::kScaleThenKick);
  move_cell_and_drift();
  update_neighbors();
  compute_forces(/*update_history=*/true, tally);
  kick_particles(HalfKick::kKickThenScale);
  kick_cell();
  if (!std::holds_alternative<FixedCell>(params_.protocol)) {
    strain_ += strain_rate_magnitude(velocity_gradient()) * params_.dt;
  }
  ++step_;
}

void Simulation::run(long steps) {
  for (long s = 0; s < steps; ++s) step(false);
}

void Simulation::reverse_motion() {
  kinetic_.reset();
  for (auto* v : {&p_.vx, &p_.vy, &p_.vz, &p_.wx, &p_.wy, &p_.wz}) {
    for (double& c : *v) c = -c;
  }
  cell_rate_ = -cell_rate_;
}

namespace {

std::vector<std::vector<double>*> particle_columns(Particles& p) {
  return {&p.radius, &p.mass, &p.x,  &p.y,  &p.z,  &p.vx, &p.vy, &p.vz, &p.wx,
          &p.wy,     &p.wz,   &p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz};
}

}  // namespace

void Simulation::save(engine::internal::BinaryWriter& w) const {
  store_forces();
  w.put_vector(p_.id);
  w.put_vector(p_.type);
  for (const auto* column : particle_columns(p_)) w.put_vector(*column);
  engine::internal::put_box(w, box_);
  engine::internal::put_matrix(w, cell_rate_);
  w.put(applied_work_);
  w.put(strain_);
  w.put(step_);
  w.put(flips_);
  engine::internal::put_tally(w, tally_);
  list_.save(w);
}

void Simulation::restore(engine::internal::BinaryReader& r) {
  kinetic_.reset();
  forces_stored_ = true;  // the columns read below hold the forces, which load_forces takes
  const std::size_t n = p_.size();
  p_.id = r.get_vector<std::int64_t>();
  p_.type = r.get_vector<int>();
  for (auto* column : particle_columns(p_)) *column = r.get_vector<double>();
  box_ = engine::internal::get_box(r);
  cell_rate_ = engine::internal::get_matrix(r);
  applied_work_ = r.get<double>();
  strain_ = r.get<double>();
  step_ = r.get<long>();
  flips_ = r.get<long>();
  tally_ = engine::internal::get_tally(r);
  list_.restore(r);
  for (auto* column : particle_columns(p_)) {
    if (column->size() != n) throw engine::internal::TruncatedData("particle count differs from the config's");
  }
  forces_.load_forces(p_);
  list_.select_candidates(p_, box_);
}

void Simulation::set_applied_stress(double pressure, double stress_ratio) {
  auto* s = std::get_if<StressControlled>(&params_.protocol);
  if (s == nullptr) throw std::logic_error("set_applied_stress: the protocol is not stress control");
  s->pressure = pressure;
  s->stress_ratio = stress_ratio;
}

SystemState Simulation::saved_system(const std::string& saved) {
  engine::internal::BinaryReader r(saved);
  SystemState s;
  s.particles.id = r.get_vector<std::int64_t>();
  s.particles.type = r.get_vector<int>();
  for (auto* column : particle_columns(s.particles)) {
    *column = r.get_vector<double>();
    if (column->size() != s.particles.id.size()) throw engine::internal::TruncatedData("particle columns differ in length");
  }
  if (s.particles.type.size() != s.particles.id.size()) throw engine::internal::TruncatedData("particle columns differ in length");
  s.box = engine::internal::get_box(r);
  return s;
}

void Simulation::restore_as_new_run(const std::string& saved) {
  engine::internal::BinaryReader r(saved);
  restore(r);
  if (!r.at_end()) throw engine::internal::TruncatedData("trailing data");
  step_ = 0;
  flips_ = 0;
  strain_ = 0;
  applied_work_ = 0;
  list_.restart_build_count();
  if (!std::holds_alternative<StressControlled>(params_.protocol)) cell_rate_ = Mat3::Zero();
}

ExtendedEnergy Simulation::extended_energy() const {
  ExtendedEnergy e;
  e.kinetic = p_.translational_kinetic_energy();
  e.rotational = p_.rotational_kinetic_energy();
  e.potential = tally_.potential_energy;
  if (const auto* s = std::get_if<StressControlled>(&params_.protocol)) {
    const Mat3 upper = cell_rate_.triangularView<Eigen::Upper>();
    e.cell_kinetic = 0.5 * cell_mass() * upper.cwiseProduct(upper).sum();
    e.pressure_volume = s->pressure * box_.volume();
    e.applied_work = applied_work_;
  }
  return e;
}

}  // namespace flowarrest
