#include "engine/lammps_data.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <numbers>
#include <optional>
#include <ostream>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <vector>

#include "engine/internal/lammps_text.h"

namespace flowarrest {

namespace {

using engine::internal::parse_whole;
using engine::internal::split_fields;
using engine::internal::trim;

constexpr std::string_view kAtomsColumns = "atom-ID atom-type diameter density x y z [ix iy iz]";
constexpr std::string_view kVelocitiesColumns = "atom-ID vx vy vz omegax omegay omegaz";
constexpr std::string_view kMassesColumns = "atom-type mass";

// LAMMPS counts an atom's periodic images in 10 bits a direction, so no file it writes or
// reads holds an atom farther out of the cell; past that, wrapping it in loses its digits.
constexpr double kMaxPeriodsOutside = 512;

double sphere_volume(double r) { return 4.0 * std::numbers::pi / 3.0 * r * r * r; }

bool is_number(std::string_view text) { return parse_whole<double>(text).has_value(); }

std::string join(const std::vector<std::string_view>& fields, std::size_t first) {
  std::string joined;
  for (std::size_t i = first; i < fields.size(); ++i) {
    if (!joined.empty()) joined += ' ';
    joined += fields[i];
  }
  return joined;
}

// The whitespace-separated fields of one line, with conversions that report a failure as
// "<file>:<line>: <context>: <field> ...".
class LineFields {
 public:
  LineFields(const std::string& file, long line, std::string_view context,
             std::vector<std::string_view> fields)
      : file_(file), line_(line), context_(context), fields_(std::move(fields)) {}

  std::size_t size() const { return fields_.size(); }
  long line() const { return line_; }
  std::string_view operator[](std::size_t i) const { return fields_[i]; }

  [[noreturn]] void fail(std::string_view message) const {
    throw DataFileError(fmt::format("{}:{}: {}: {}", file_, line_, context_, message));
  }

  double real(std::size_t i, std::string_view field) const {
    std::errc error;
    const std::optional<double> value = parse_whole<double>(fields_[i], &error);
    if (!value) {
      fail(error == std::errc::result_out_of_range
               ? fmt::format("{} '{}' is outside the range of a double", field, fields_[i])
               : fmt::format("{} '{}' is not a number", field, fields_[i]));
    }
    if (!std::isfinite(*value)) fail(fmt::format("{} '{}' is not finite", field, fields_[i]));
    return *value;
  }

  double positive(std::size_t i, std::string_view field) const {
    const double value = real(i, field);
    if (!(value > 0)) fail(fmt::format("{} must be > 0, got {}", field, fields_[i]));
    return value;
  }

  std::int64_t integer(std::size_t i, std::string_view field) const {
    std::errc error;
    const std::optional<std::int64_t> value = parse_whole<std::int64_t>(fields_[i], &error);
    if (!value) fail(fmt::format("{} '{}' is not an integer", field, fields_[i]));
    return *value;
  }

  std::int64_t integer_at_least(std::size_t i, std::string_view field, std::int64_t least) const {
    const std::int64_t value = integer(i, field);
    if (value < least) fail(fmt::format("{} must be >= {}, got {}", field, least, value));
    return value;
  }

 private:
  const std::string& file_;
  long line_;
  std::string_view context_;
  std::vector<std::string_view> fields_;
};

enum class HeaderKey { kAtoms, kAtomTypes, kXBounds, kYBounds, kZBounds, kTilts };

struct HeaderKeyword {
  HeaderKey key;
  std::string_view name;
  std::size_t words;
  std::size_t values;
};

constexpr std::array<HeaderKeyword, 6> kHeaderKeywords{{
    {HeaderKey::kAtoms, "atoms", 1, 1},
    {HeaderKey::kAtomTypes, "atom types", 2, 1},
    {HeaderKey::kXBounds, "xlo xhi", 2, 2},
    {HeaderKey::kYBounds, "ylo yhi", 2, 2},
    {HeaderKey::kZBounds, "zlo zhi", 2, 2},
    {HeaderKey::kTilts, "xy xz yz", 3, 3},
}};

constexpr std::string_view kHeaderKeywordList =
    "atoms, atom types, xlo xhi, ylo yhi, zlo zhi, xy xz yz";

const HeaderKeyword* match_header_keyword(const std::vector<std::string_view>& fields) {
  for (const HeaderKeyword& keyword : kHeaderKeywords) {
    if (fields.size() >= keyword.words &&
        join(fields, fields.size() - keyword.words) == keyword.name) {
      return &keyword;
    }
  }
  return nullptr;
}

struct CountLine {
  std::int64_t count = 0;
  long line = 0;  // 0: not given
};

struct BoundsLine {
  double lo = 0, hi = 1;
  long line = 0;
};

struct TiltLine {
  double xy = 0, xz = 0, yz = 0;
  long line = 0;
};

struct AtomRecord {
  std::int64_t id;
  int type;
  double diameter, density, x, y, z;
};

struct VelocityRecord {
  std::int64_t id;
  std::array<double, 6> values;  // vx vy vz omegax omegay omegaz
  long line;
};

enum class Section { kHeader, kAtoms, kVelocities, kMasses };

class DataFileParser {
 public:
  explicit DataFileParser(const std::string& file) : file_(file) {}

  SystemState parse(std::istream& in) {
    std::string text;
    long number = 0;
    while (std::getline(in, text)) {
      ++number;
      if (number > 1) handle_line(number, text);  // line 1 is a free-form title
    }
    if (in.bad()) fail(fmt::format("read error after line {}", number));
    if (number == 0) fail("file is empty");
    return finish();
  }

 private:
  [[noreturn]] void fail(std::string_view message) const {
    throw DataFileError(fmt::format("{}: {}", file_, message));
  }
  [[noreturn]] void fail_at(long line, std::string_view message) const {
    throw DataFileError(fmt::format("{}:{}: {}", file_, line, message));
  }

  void handle_line(long number, std::string_view text) {
    const std::size_t hash = text.find('#');
    const std::string_view body = text.substr(0, hash);
    const std::string_view comment =
        hash == std::string_view::npos ? std::string_view() : text.substr(hash + 1);
    std::vector<std::string_view> fields = split_fields(body);
    if (fields.empty()) return;
    // Section keywords are capitalised and header keywords are not, which is how LAMMPS's
    // own files tell them apart too.
    if (std::isupper(static_cast<unsigned char>(fields[0][0]))) {
      begin_section(number, trim(body), trim(comment));
      return;
    }
    switch (section_) {
      case Section::kHeader:
        return header_line(number, std::move(fields));
      case Section::kAtoms:
        return atoms_line(LineFields(file_, number, "Atoms", std::move(fields)));
      case Section::kVelocities:
        return velocities_line(LineFields(file_, number, "Velocities", std::move(fields)));
      case Section::kMasses:
        return masses_line(LineFields(file_, number, "Masses", std::move(fields)));
    }
  }

  void header_line(long number, std::vector<std::string_view> fields) {
    const HeaderKeyword* keyword = match_header_keyword(fields);
    if (keyword == nullptr) {
      const auto first_word = std::find_if_not(fields.begin(), fields.end(), is_number);
      if (first_word == fields.end()) {
        fail_at(number, fmt::format("header line has numbers but no keyword (expected one of: "
                                    "{})",
                                    kHeaderKeywordList));
      }
      fail_at(number, fmt::format("unsupported header keyword '{}' (atom_style sphere files "
                                  "may declare only: {})",
                                  join(fields, first_word - fields.begin()), kHeaderKeywordList));
    }
    const LineFields line(file_, number, keyword->name, std::move(fields));
    const std::size_t values = line.size() - keyword->words;
    if (values != keyword->values) {
      line.fail(fmt::format("expected {} number{} before the keyword, got {}", keyword->values,
                            keyword->values == 1 ? "" : "s", values));
    }
    long& first = header_lines_[static_cast<std::size_t>(keyword->key)];
    if (first != 0) line.fail(fmt::format("duplicate header line (first at line {})", first));
    first = number;
    store_header_values(*keyword, line);
  }

  void store_header_values(const HeaderKeyword& keyword, const LineFields& line) {
    switch (keyword.key) {
      case HeaderKey::kAtoms:
        atoms_declared_ = {line.integer_at_least(0, "count", 0), line.line()};
        return;
      case HeaderKey::kAtomTypes:
        types_declared_ = {line.integer_at_least(0, "count", 1), line.line()};
        return;
      case HeaderKey::kXBounds:
      case HeaderKey::kYBounds:
      case HeaderKey::kZBounds:
        bounds_[static_cast<std::size_t>(keyword.key) -
                static_cast<std::size_t>(HeaderKey::kXBounds)] = bounds(keyword, line);
        return;
      case HeaderKey::kTilts:
        tilts_ = {line.real(0, "xy"), line.real(1, "xz"), line.real(2, "yz"), line.line()};
        return;
    }
  }

  static BoundsLine bounds(const HeaderKeyword& keyword, const LineFields& line) {
    const std::vector<std::string_view> names = split_fields(keyword.name);
    const double lo = line.real(0, names[0]);
    const double hi = line.real(1, names[1]);
    if (!(hi > lo)) {
      line.fail(fmt::format("{} ({}) must be greater than {} ({})", names[1], line[1], names[0],
                            line[0]));
    }
    if (!std::isfinite(hi - lo)) line.fail("box length overflows a double");
    return {lo, hi, line.line()};
  }

  void finish_header() {
    if (header_done_) return;
    for (const HeaderKeyword& keyword : kHeaderKeywords) {
      if (keyword.key != HeaderKey::kTilts &&
          header_lines_[static_cast<std::size_t>(keyword.key)] == 0) {
        fail(fmt::format("missing '{}' header line", keyword.name));
      }
    }
    const Vec3 lo(bounds_[0].lo, bounds_[1].lo, bounds_[2].lo);
    const double lx = bounds_[0].hi - bounds_[0].lo, ly = bounds_[1].hi - bounds_[1].lo,
                 lz = bounds_[2].hi - bounds_[2].lo;
    check_volume(lx, ly, lz);
    box_ = TriclinicBox(lo, lx, ly, lz, tilts_.xy, tilts_.xz, tilts_.yz);
    header_done_ = true;
  }

  // Each length may be finite and positive while their product overflows or underflows, and
  // every density and stress divides by the volume.
  void check_volume(double lx, double ly, double lz) const {
    const double volume = lx * ly * lz;
    if (!(volume > 0) || !std::isfinite(volume)) {
      fail(fmt::format("the cell's volume {:.17g} x {:.17g} x {:.17g} (lines {}, {} and {}) is {}",
                       lx, ly, lz, bounds_[0].line, bounds_[1].line, bounds_[2].line,
                       volume > 0 ? "beyond the range of a double" : "too small for a double"));
    }
  }

  // Measured against the cell's extent along each axis, tilts included, so that an absurd
  // tilt is left to the cell's own checks instead of blaming every atom.
  void check_near_cell(const LineFields& line, const AtomRecord& atom) const {
    constexpr std::array<std::string_view, 3> kAxes{"x", "y", "z"};
    const std::array<double, 3> from_lo{atom.x - box_.lo()[0], atom.y - box_.lo()[1],
                                        atom.z - box_.lo()[2]};
    const std::array<double, 3> extent{box_.lx() + std::fabs(box_.xy()) + std::fabs(box_.xz()),
                                       box_.ly() + std::fabs(box_.yz()), box_.lz()};
    for (std::size_t k = 0; k < 3; ++k) {
      if (!(std::fabs(from_lo[k]) <= kMaxPeriodsOutside * extent[k])) {
        line.fail(fmt::format("{} = {} lies more than {} cell lengths outside the cell (its "
                              "periodic image cannot be found)",
                              kAxes[k], line[4 + k], kMaxPeriodsOutside));
      }
    }
  }

  // The mass and the moment of inertia (up to its factor) divide every kick: a product of
  // finite positive numbers that overflows or underflows would make them infinite.
  static void check_mass(const LineFields& line, const AtomRecord& atom) {
    const double r = atom.diameter / 2;
    const double mass = sphere_volume(r) * atom.density;
    const double inertia = mass * r * r;
    if (!(mass > 0) || !std::isfinite(mass) || !(inertia > 0) || !std::isfinite(inertia)) {
      line.fail(fmt::format("diameter {} and density {} give a mass {:.6g} and a moment of "
                            "inertia {:.6g} m r^2 = {:.6g}: both must be positive finite doubles",
                            line[2], line[3], mass, kInertiaFactor, kInertiaFactor * inertia));
    }
  }

  void begin_section(long number, std::string_view name, std::string_view comment) {
    finish_header();
    if (name == "Atoms") {
      const std::vector<std::string_view> style = split_fields(comment);
      if (!style.empty() && style[0] != "sphere") {
        fail_at(number, fmt::format("Atoms: section is marked '# {}', but only atom_style "
                                    "sphere is supported",
                                    style[0]));
      }
      enter_section(number, Section::kAtoms, name, &atoms_section_line_);
    } else if (name == "Velocities") {
      enter_section(number, Section::kVelocities, name, &velocities_section_line_);
    } else if (name == "Masses") {
      enter_section(number, Section::kMasses, name, &masses_section_line_);
    } else {
      fail_at(number, fmt::format("unsupported section '{}' (atom_style sphere files may "
                                  "contain only Atoms, Velocities and Masses)",
                                  name));
    }
  }

  void enter_section(long number, Section section, std::string_view name, long* first_line) {
    if (*first_line != 0) {
      fail_at(number, fmt::format("{}: duplicate section (first at line {})", name, *first_line));
    }
    *first_line = number;
    section_ = section;
  }

  int atom_type(const LineFields& line, std::size_t i) const {
    const std::int64_t type = line.integer(i, "atom-type");
    if (type < 1 || type > types_declared_.count) {
      line.fail(fmt::format("atom-type {} outside 1..{} (atom types declared at line {})", type,
                            types_declared_.count, types_declared_.line));
    }
    return static_cast<int>(type);
  }

  void atoms_line(const LineFields& line) {
    if (line.size() != 7 && line.size() != 10) {
      line.fail(fmt::format("expected 7 or 10 columns ({}), got {}", kAtomsColumns, line.size()));
    }
    const AtomRecord atom{line.integer_at_least(0, "atom-ID", 1),
                          atom_type(line, 1),
                          line.positive(2, "diameter"),
                          line.positive(3, "density"),
                          line.real(4, "x"),
                          line.real(5, "y"),
                          line.real(6, "z")};
    constexpr std::array<std::string_view, 3> kImageFlags{"ix", "iy", "iz"};
    for (std::size_t k = 0; k < 3 && line.size() == 10; ++k) line.integer(7 + k, kImageFlags[k]);
    check_mass(line, atom);
    check_near_cell(line, atom);
    const auto [first, inserted] = atom_lines_.emplace(atom.id, line.line());
    if (!inserted) {
      line.fail(fmt::format("duplicate atom-ID {} (first at line {})", atom.id, first->second));
    }
    atoms_.push_back(atom);
  }

  void velocities_line(const LineFields& line) {
    if (line.size() != 7) {
      line.fail(fmt::format("expected 7 columns ({}), got {}", kVelocitiesColumns, line.size()));
    }
    constexpr std::array<std::string_view, 6> kNames{"vx",     "vy",     "vz",
                                                     "omegax", "omegay", "omegaz"};
    VelocityRecord velocity{line.integer_at_least(0, "atom-ID", 1), {}, line.line()};
    for (std::size_t k = 0; k < 6; ++k) velocity.values[k] = line.real(1 + k, kNames[k]);
    const auto [first, inserted] = velocity_lines_.emplace(velocity.id, line.line());
    if (!inserted) {
      line.fail(fmt::format("duplicate atom-ID {} (first at line {})", velocity.id, first->second));
    }
    velocities_.push_back(velocity);
  }

  // Checked so that a malformed file is caught, then dropped: per-atom density sets mass.
  void masses_line(const LineFields& line) {
    if (line.size() != 2) {
      line.fail(fmt::format("expected 2 columns ({}), got {}", kMassesColumns, line.size()));
    }
    atom_type(line, 0);
    line.positive(1, "mass");
  }

  SystemState finish() {
    finish_header();
    const auto declared = static_cast<std::size_t>(atoms_declared_.count);
    if (declared > 0 && atoms_section_line_ == 0) {
      fail(fmt::format("no Atoms section, but line {} declares {} atoms", atoms_declared_.line,
                       declared));
    }
    if (atoms_.size() != declared) {
      fail_at(atoms_section_line_,
              fmt::format("Atoms: section lists {} atoms, but line {} declares {}", atoms_.size(),
                          atoms_declared_.line, declared));
    }
    std::sort(atoms_.begin(), atoms_.end(),
              [](const AtomRecord& a, const AtomRecord& b) { return a.id < b.id; });
    SystemState state{Particles{}, box_};
    for (const AtomRecord& a : atoms_) {
      state.particles.add(a.id, a.type, a.diameter / 2, a.density, a.x, a.y, a.z);
    }
    if (velocities_section_line_ != 0) apply_velocities(&state.particles);
    return state;
  }

  // Finite velocities can still carry an energy beyond a double, which the run's first sample
  // would hold. Returns the atom's kinetic energy.
  double kinetic_energy(const Particles& p, std::size_t i, const VelocityRecord& v) const {
    const double translational = 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
    const double rotational = 0.5 * kInertiaFactor * p.mass[i] * p.radius[i] * p.radius[i] *
                              (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
    if (!std::isfinite(translational) || !std::isfinite(rotational)) {
      fail_at(v.line, fmt::format("Velocities: atom-ID {}: its kinetic energy ({:.6g} "
                                  "translational, {:.6g} rotational) is beyond the range of a "
                                  "double",
                                  v.id, translational, rotational));
    }
    return translational + rotational;
  }

  void apply_velocities(Particles* p) const {
    std::vector<bool> covered(p->size(), false);
    double total_energy = 0;
    for (const VelocityRecord& v : velocities_) {
      const auto found = std::lower_bound(p->id.begin(), p->id.end(), v.id);
      if (found == p->id.end() || *found != v.id) {
        fail_at(v.line, fmt::format("Velocities: atom-ID {} is not in the Atoms section", v.id));
      }
      const auto i = static_cast<std::size_t>(found - p->id.begin());
      p->vx[i] = v.values[0];
      p->vy[i] = v.values[1];
      p->vz[i] = v.values[2];
      p->wx[i] = v.values[3];
      p->wy[i] = v.values[4];
      p->wz[i] = v.values[5];
      total_energy += kinetic_energy(*p, i, v);
      if (!std::isfinite(total_energy)) {
        fail_at(v.line, fmt::format("Velocities: the kinetic energy summed to atom-ID {} is "
                                    "beyond the range of a double",
                                    v.id));
      }
      covered[i] = true;
    }
    const auto missing = std::find(covered.begin(), covered.end(), false);
    if (missing != covered.end()) {
      fail_at(velocities_section_line_,
              fmt::format("Velocities: no entry for atom-ID {} ({} of {} atoms missing)",
                          p->id[static_cast<std::size_t>(missing - covered.begin())],
                          std::count(covered.begin(), covered.end(), false), p->size()));
    }
  }

  const std::string& file_;
  Section section_ = Section::kHeader;
  std::array<long, kHeaderKeywords.size()> header_lines_{};
  CountLine atoms_declared_, types_declared_;
  std::array<BoundsLine, 3> bounds_;
  TiltLine tilts_;
  bool header_done_ = false;
  TriclinicBox box_;
  long atoms_section_line_ = 0, velocities_section_line_ = 0, masses_section_line_ = 0;
  std::vector<AtomRecord> atoms_;
  std::unordered_map<std::int64_t, long> atom_lines_;
  std::vector<VelocityRecord> velocities_;
  std::unordered_map<std::int64_t, long> velocity_lines_;
};

// A file LAMMPS or this reader would reject is better refused here, where the culprit is
// still known.
void check_writable(const Particles& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] < 1 || p.type[i] < 1 || !(p.radius[i] > 0) || !(p.mass[i] > 0)) {
      throw std::invalid_argument(fmt::format(
          "write_lammps_data: particle {} (id {}, type {}, radius {}, mass {}) needs id >= 1, "
          "type >= 1, radius > 0 and mass > 0",
          i, p.id[i], p.type[i], p.radius[i], p.mass[i]));
    }
  }
}

}  // namespace

SystemState parse_lammps_data(std::istream& in, const std::string& name_for_errors) {
  return DataFileParser(name_for_errors).parse(in);
}

SystemState read_lammps_data(const std::string& path) {
  std::ifstream in = engine::internal::open_for_reading(path, "data file");
  return parse_lammps_data(in, path);
}

void write_lammps_data(std::ostream& out, const Particles& p, const TriclinicBox& box) {
  check_writable(p);
  const int types = p.size() == 0 ? 1 : *std::max_element(p.type.begin(), p.type.end());
  const Vec3& lo = box.lo();
  fmt::memory_buffer buf;
  auto to = std::back_inserter(buf);
  fmt::format_to(to, "LAMMPS data file (atom_style sphere) written by flowarrest\n\n");
  fmt::format_to(to, "{} atoms\n{} atom types\n\n", p.size(), types);
  fmt::format_to(to, "{:.17g} {:.17g} xlo xhi\n", lo[0], lo[0] + box.lx());
  fmt::format_to(to, "{:.17g} {:.17g} ylo yhi\n", lo[1], lo[1] + box.ly());
  fmt::format_to(to, "{:.17g} {:.17g} zlo zhi\n", lo[2], lo[2] + box.lz());
  // Written even when zero so that LAMMPS makes the box triclinic and lets fix deform tilt it.
  fmt::format_to(to, "{:.17g} {:.17g} {:.17g} xy xz yz\n", box.xy(), box.xz(), box.yz());
  fmt::format_to(to, "\nAtoms # sphere\n\n");
  const std::vector<std::size_t> rows = p.indices_by_id();
  for (std::size_t i : rows) {
    fmt::format_to(to, "{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[i], p.type[i],
                   2 * p.radius[i], p.mass[i] / sphere_volume(p.radius[i]), p.x[i], p.y[i], p.z[i]);
  }
  fmt::format_to(to, "\nVelocities\n\n");
  for (std::size_t i : rows) {
    fmt::format_to(to, "{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[i], p.vx[i],
                   p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i]);
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
}

}  // namespace flowarrest
