#include "engine/simulation.h"

#include <cmath>
#include <stdexcept>

namespace flowarrest {

namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// exp(-L h) for a strictly upper-triangular L, where the series stops at L^2.
Mat3 streaming_map(const Mat3& L, double h) {
  return Mat3::Identity() - h * L + 0.5 * h * h * L * L;
}

}  // namespace

std::string protocol_name(const Protocol& p) {
  return std::visit(Overloaded{[](const FixedCell&) { return std::string("nve"); },
                               [](const RateControlledShear&) { return std::string("shear_rate"); }},
                    p);
}

Simulation::Simulation(Particles particles, TriclinicBox box, SimulationParams params)
    : p_(std::move(particles)), box_(box), params_(params), list_(params.skin) {
  if (p_.size() < 2) throw std::invalid_argument("need at least 2 particles");
  if (!(params_.dt > 0)) throw std::invalid_argument("dt must be positive");
  if (!(params_.skin > 0)) throw std::invalid_argument("skin must be positive");
  list_.build(p_, box_);
  compute_forces(/*update_history=*/false, /*tally=*/true);
}

Mat3 Simulation::velocity_gradient() const {
  return std::visit(Overloaded{[](const FixedCell&) -> Mat3 { return Mat3::Zero(); },
                               [&](const RateControlledShear& s) -> Mat3 {
                                 Mat3 hdot = Mat3::Zero();
                                 hdot(0, 1) = s.shear_rate * box_.ly();
                                 return hdot * box_.h_inverse();
                               }},
                    params_.protocol);
}

void Simulation::refresh() { compute_forces(false, true); }

void Simulation::compute_forces(bool update_history, bool tally) {
  ForceCall call{&params_.contact, params_.dt, update_history, velocity_gradient()};
  compute_contact_forces(p_, box_, list_, call, tally ? &tally_ : nullptr);
}

void Simulation::half_kick(bool before_drift) {
  // Same expressions as LAMMPS fix nve/sphere, so that rounding matches.
  const double dtf = 0.5 * params_.dt;
  const double dtfrotate = dtf / kInertiaFactor;
  const Mat3 L = velocity_gradient();
  const bool streaming = L != Mat3::Zero();
  const Mat3 m = streaming_map(L, dtf);
  const std::size_t n = p_.size();
  // The SLLOD streaming term is applied on the outside of the pair of kicks, so the step
  // stays a palindrome and therefore time-reversible.
  auto stream = [&](std::size_t i) {
    const Vec3 v = m * Vec3(p_.vx[i], p_.vy[i], p_.vz[i]);
    p_.vx[i] = v[0];
    p_.vy[i] = v[1];
    p_.vz[i] = v[2];
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (streaming && before_drift) stream(i);
    const double dtfm = dtf / p_.mass[i];
    p_.vx[i] += dtfm * p_.fx[i];
    p_.vy[i] += dtfm * p_.fy[i];
    p_.vz[i] += dtfm * p_.fz[i];
    const double dtirotate = dtfrotate / (p_.radius[i] * p_.radius[i] * p_.mass[i]);
    p_.wx[i] += dtirotate * p_.tx[i];
    p_.wy[i] += dtirotate * p_.ty[i];
    p_.wz[i] += dtirotate * p_.tz[i];
    if (streaming && !before_drift) stream(i);
  }
}

void Simulation::drift() {
  const double dtv = params_.dt;
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) {
    p_.x[i] += dtv * p_.vx[i];
    p_.y[i] += dtv * p_.vy[i];
    p_.z[i] += dtv * p_.vz[i];
  }
}

void Simulation::move_cell(double duration) {
  const auto* shear = std::get_if<RateControlledShear>(&params_.protocol);
  if (!shear) return;
  Mat3 h = box_.h();
  h(0, 1) += shear->shear_rate * box_.ly() * duration;
  const TriclinicBox next = box_.with_matrix(h);
  const Mat3 f = next.h() * box_.h_inverse();
  const Vec3 lo = box_.lo();
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3 r = lo + f * (Vec3(p_.x[i], p_.y[i], p_.z[i]) - lo);
    p_.x[i] = r[0];
    p_.y[i] = r[1];
    p_.z[i] = r[2];
  }
  box_ = next;
}

void Simulation::update_neighbors() {
  if (box_.needs_flip()) {
    TriclinicBox flipped;
    box_.flipped(&flipped);
    box_ = flipped;
    ++flips_;
    list_.build(p_, box_);  // image codes refer to the old basis
  } else if (list_.needs_rebuild(p_, box_)) {
    list_.build(p_, box_);
  }
}

void Simulation::step(bool tally) {
  // The cell moves by half a step on either side of the drift: that splitting integrates
  // dr/dt = v + L r exactly for a constant v and L^2 = 0, and keeps the step a palindrome.
  half_kick(true);
  move_cell(0.5 * params_.dt);
  drift();
  move_cell(0.5 * params_.dt);
  update_neighbors();
  compute_forces(/*update_history=*/true, tally);
  half_kick(false);
  ++step_;
}

void Simulation::run(long steps) {
  for (long s = 0; s < steps; ++s) step(false);
}

}  // namespace flowarrest
