#include "engine/observables.h"

#include <cmath>

#include "engine/cell_dynamics.h"

namespace flowarrest {

double deviatoric_magnitude(const Mat3& a) {
  const Mat3 dev = a - a.trace() / 3 * Mat3::Identity();
  return std::sqrt(dev.cwiseProduct(dev).sum() / 2);
}

double inertial_number(double strain_rate, double pressure) {
  return pressure > 0 ? strain_rate * std::sqrt(kUnitDensity / pressure) : 0.0;
}

Sample take_sample(const Simulation& sim) {
  const Particles& p = sim.particles();
  const TriclinicBox& box = sim.box();
  const ContactTally& t = sim.last_tally();
  Sample s;
  s.step = sim.step_count();
  s.time = sim.time();
  s.volume = box.volume();
  s.phi = p.solid_volume() / s.volume;
  s.stress = (t.virial + t.virial.transpose()) / (2 * s.volume);
  s.pressure = s.stress.trace() / 3;
  s.shear_stress = deviatoric_magnitude(s.stress);
  s.stress_ratio = s.pressure > 0 ? s.shear_stress / s.pressure : 0;
  s.contacts = t.contacts;
  s.sliding = t.sliding;
  s.coordination = 2.0 * static_cast<double>(t.contacts) / static_cast<double>(p.size());
  if (t.contacts > 0) {
    s.fabric = 7.5 * (t.normals / static_cast<double>(t.contacts) - Mat3::Identity() / 3);
    s.fabric_anisotropy = std::sqrt(s.fabric.cwiseProduct(s.fabric).sum() / 2);
  }
  s.kinetic_translational = p.translational_kinetic_energy();
  s.kinetic_rotational = p.rotational_kinetic_energy();
  s.potential = t.potential_energy;
  s.velocity_gradient = sim.velocity_gradient();
  s.strain_rate = strain_rate_magnitude(s.velocity_gradient);
  s.inertial_number = inertial_number(s.strain_rate, s.pressure);
  const ExtendedEnergy e = sim.extended_energy();
  s.cell_kinetic = e.cell_kinetic;
  s.applied_work = e.applied_work;
  s.lx = box.lx();
  s.ly = box.ly();
  s.lz = box.lz();
  s.xy = box.xy();
  s.xz = box.xz();
  s.yz = box.yz();
  s.flips = sim.flips();
  s.neighbor_builds = sim.neighbor_list().builds();
  return s;
}

}  // namespace flowarrest
