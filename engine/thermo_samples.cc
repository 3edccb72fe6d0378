#include "engine/thermo_samples.h"

#include <cmath>
#include <fmt/format.h>

#include "engine/cell_dynamics.h"

namespace flowarrest {

namespace {

// One thermo row's values by name.
struct ThermoRow {
  long step;
  double time;
  Mat3 h;       // upper triangular
  Mat3 stress;  // symmetric
  double phi, z;
};

class ThermoColumns {
 public:
  explicit ThermoColumns(const ThermoTable& table) {
    for (std::size_t k = 0; k < kThermoSampleColumns.size(); ++k) {
      index_[k] = table.column(kThermoSampleColumns[k],
                               "needed to judge the run; bench/lammps/in.crosscheck prints "
                               "every one");
    }
  }

  ThermoRow row(const std::vector<double>& v) const {
    auto at = [&](std::size_t k) { return v[index_[k]]; };
    ThermoRow r;
    r.step = std::lround(at(0));
    r.time = at(1);
    r.h << at(2), at(5), at(6), 0, at(3), at(7), 0, 0, at(4);
    r.stress << at(8), at(11), at(12), at(11), at(9), at(13), at(12), at(13), at(10);
    r.phi = at(14);
    r.z = at(15);
    return r;
  }

 private:
  std::array<std::size_t, kThermoSampleColumns.size()> index_{};
};

Mat3 upper_triangular_inverse(const Mat3& h) {
  const double lx = h(0, 0), ly = h(1, 1), lz = h(2, 2), xy = h(0, 1), xz = h(0, 2),
               yz = h(1, 2);
  Mat3 inv;
  inv << 1 / lx, -xy / (lx * ly), (xy * yz - ly * xz) / (lx * ly * lz), 0, 1 / ly,
      -yz / (ly * lz), 0, 0, 1 / lz;
  return inv;
}

// LAMMPS moves a tilt by a whole box length when it flips the box; nothing else changes a
// tilt by half a box length between two rows unless the rows are far too sparse to follow
// the flow anyway.
bool flipped_between(const ThermoRow& a, const ThermoRow& b) {
  const double lx = b.h(0, 0), ly = b.h(1, 1);
  return std::fabs(b.h(0, 1) - a.h(0, 1)) > lx / 2 || std::fabs(b.h(0, 2) - a.h(0, 2)) > lx / 2 ||
         std::fabs(b.h(1, 2) - a.h(1, 2)) > ly / 2;
}

// L = Hdot H^-1 over the interval from a to b, with H at the interval's midpoint.
Mat3 velocity_gradient_between(const ThermoRow& a, const ThermoRow& b) {
  const Mat3 h_dot = (b.h - a.h) / (b.time - a.time);
  return h_dot * upper_triangular_inverse((a.h + b.h) / 2);
}

Sample sample_of(const ThermoRow& r, const Mat3& velocity_gradient, long flips) {
  Sample s;
  s.step = r.step;
  s.time = r.time;
  s.volume = r.h(0, 0) * r.h(1, 1) * r.h(2, 2);
  s.phi = r.phi;
  s.stress = r.stress;
  s.pressure = r.stress.trace() / 3;
  s.shear_stress = deviatoric_magnitude(r.stress);
  s.stress_ratio = s.pressure > 0 ? s.shear_stress / s.pressure : 0;
  s.coordination = r.z;
  s.velocity_gradient = velocity_gradient;
  s.strain_rate = strain_rate_magnitude(velocity_gradient);
  // As a flowarrest sample has it: at the measured pressure (the judge uses the applied one).
  s.inertial_number = inertial_number(s.strain_rate, s.pressure);
  s.lx = r.h(0, 0);
  s.ly = r.h(1, 1);
  s.lz = r.h(2, 2);
  s.xy = r.h(0, 1);
  s.xz = r.h(0, 2);
  s.yz = r.h(1, 2);
  s.flips = flips;
  return s;
}

}  // namespace

ThermoSamples thermo_samples(const ThermoTable& table) {
  const ThermoColumns columns(table);
  if (table.rows.size() < 2) {
    throw LammpsLogError(fmt::format(
        "{}: {} thermo row{}: the strain rate needs at least two (finite differences of the "
        "cell)",
        table.source, table.rows.size(), table.rows.size() == 1 ? "" : "s"));
  }
  std::vector<ThermoRow> rows;
  rows.reserve(table.rows.size());
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    rows.push_back(columns.row(table.rows[i]));
    if (i > 0 && !(rows[i].time > rows[i - 1].time)) {
      throw LammpsLogError(fmt::format("{}:{}: column 'Time': {} does not follow {} (line {})",
                                       table.source, table.lines[i], rows[i].time,
                                       rows[i - 1].time, table.lines[i - 1]));
    }
  }
  ThermoSamples out;
  out.samples.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    // Row i ends the interval from row i - 1; the first row takes the first interval.
    const ThermoRow& from = rows[i == 0 ? 0 : i - 1];
    const ThermoRow& to = rows[i == 0 ? 1 : i];
    if (flipped_between(from, to)) {
      if (i > 0) ++out.flip_intervals;
      continue;
    }
    out.samples.push_back(sample_of(rows[i], velocity_gradient_between(from, to), out.flip_intervals));
  }
  return out;
}

}  // namespace flowarrest
