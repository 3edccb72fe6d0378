#include "engine/lammps_dump.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "engine/internal/lammps_text.h"

namespace flowarrest {

namespace {

using engine::internal::parse_whole;
using engine::internal::split_fields;
using engine::internal::trim;

constexpr std::string_view kAtomColumns =
    "id type radius x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz";

// Hands out the non-blank lines of a dump, remembering where the current one is so that
// errors can point at it.
class DumpLines {
 public:
  DumpLines(std::istream& in, const std::string& file) : in_(in), file_(file) {}

  bool next() {
    while (std::getline(in_, text_)) {
      ++number_;
      if (!trim(text_).empty()) return true;
    }
    if (in_.bad()) fail_file(fmt::format("read error after line {}", number_));
    at_end_ = true;
    return false;
  }

  std::string_view text() const { return text_; }
  std::vector<std::string_view> fields() const { return split_fields(text_); }
  // The words after "ITEM:", or nothing when this is not an ITEM line.
  std::optional<std::vector<std::string_view>> item() const {
    const std::string_view line = trim(text_);
    if (at_end_ || !line.starts_with("ITEM:")) return std::nullopt;
    return split_fields(line.substr(5));
  }

  [[noreturn]] void fail(std::string_view message) const {
    if (at_end_ && number_ == 0) fail_file(message);
    if (at_end_) {
      throw DataFileError(fmt::format("{}:{}: {} (the file ends here)", file_, number_, message));
    }
    throw DataFileError(fmt::format("{}:{}: {}", file_, number_, message));
  }
  [[noreturn]] void fail_file(std::string_view message) const {
    throw DataFileError(fmt::format("{}: {}", file_, message));
  }

  // The next line, which must exist and not be an ITEM line.
  void next_value_line(std::string_view what) {
    if (!next()) fail(fmt::format("missing {}", what));
    if (item()) fail(fmt::format("expected {}, got '{}'", what, trim(text_)));
  }

 private:
  std::istream& in_;
  const std::string& file_;
  std::string text_;
  long number_ = 0;
  bool at_end_ = false;
};

bool item_is(const std::optional<std::vector<std::string_view>>& item,
             std::initializer_list<std::string_view> words) {
  return item && item->size() >= words.size() &&
         std::equal(words.begin(), words.end(), item->begin());
}

// Advances to the named ITEM line and returns its words after the name.
std::vector<std::string_view> expect_item(DumpLines* lines,
                                          std::initializer_list<std::string_view> words) {
  std::string name;
  for (std::string_view w : words) name += fmt::format(" {}", w);
  if (!lines->next()) lines->fail(fmt::format("missing 'ITEM:{}'", name));
  const auto item = lines->item();
  if (!item_is(item, words)) {
    lines->fail(fmt::format("expected 'ITEM:{}', got '{}'", name, trim(lines->text())));
  }
  return {item->begin() + static_cast<std::ptrdiff_t>(words.size()), item->end()};
}

template <typename Number>
Number single_number(DumpLines* lines, std::string_view item) {
  lines->next_value_line(fmt::format("the {} value", item));
  const std::vector<std::string_view> fields = lines->fields();
  const auto value = fields.size() == 1 ? parse_whole<Number>(fields[0]) : std::nullopt;
  if (!value) {
    lines->fail(fmt::format("{}: expected one {}, got '{}'", item,
                            std::is_integral_v<Number> ? "integer" : "number",
                            trim(lines->text())));
  }
  return *value;
}

// ITEM: UNITS and ITEM: TIME carry nothing the engine keeps.
void skip_optional_items(DumpLines* lines) {
  while (true) {
    const auto item = lines->item();
    if (item_is(item, {"UNITS"})) {
      lines->next_value_line("the UNITS value");
    } else if (item_is(item, {"TIME"})) {
      single_number<double>(lines, "TIME");
    } else {
      return;
    }
    if (!lines->next()) lines->fail("missing 'ITEM: TIMESTEP'");
  }
}

struct BoundsRow {
  double lo, hi, tilt;
};

BoundsRow bounds_row(DumpLines* lines, bool triclinic, std::string_view names) {
  lines->next_value_line(fmt::format("a BOX BOUNDS line ({})", names));
  const std::vector<std::string_view> fields = lines->fields();
  const std::size_t expected = triclinic ? 3 : 2;
  if (fields.size() != expected) {
    lines->fail(fmt::format("BOX BOUNDS: expected {} numbers ({}), got {}", expected, names,
                            fields.size()));
  }
  std::array<double, 3> values{0, 0, 0};
  for (std::size_t k = 0; k < expected; ++k) {
    const auto value = parse_whole<double>(fields[k]);
    if (!value || !std::isfinite(*value)) {
      lines->fail(fmt::format("BOX BOUNDS: '{}' is not a finite number", fields[k]));
    }
    values[k] = *value;
  }
  return {values[0], values[1], values[2]};
}

void check_extent(const DumpLines& lines, std::string_view axis, double lo, double hi) {
  if (!(hi > lo) || !std::isfinite(hi - lo)) {
    lines.fail(
        fmt::format("BOX BOUNDS: {} extent [{}, {}] without the tilts is empty or not "
                    "finite",
                    axis, lo, hi));
  }
}

// Reads the three bounds lines and undoes LAMMPS's bounding-box convention (see
// write_lammps_dump) to recover the cell.
TriclinicBox read_box(DumpLines* lines, const std::vector<std::string_view>& words) {
  const bool triclinic =
      words.size() >= 3 && words[0] == "xy" && words[1] == "xz" && words[2] == "yz";
  const std::size_t flags = words.size() - (triclinic ? 3 : 0);
  if (!words.empty() && words[0] == "abc") {
    lines->fail("BOX BOUNDS: general triclinic ('abc origin') dumps are not supported");
  }
  if (flags != 3) {
    lines->fail(fmt::format("BOX BOUNDS: expected [xy xz yz] and 3 boundary flags, got '{}'",
                            trim(lines->text())));
  }
  const BoundsRow x =
      bounds_row(lines, triclinic, triclinic ? "xlo_bound xhi_bound xy" : "xlo xhi");
  const BoundsRow y =
      bounds_row(lines, triclinic, triclinic ? "ylo_bound yhi_bound xz" : "ylo yhi");
  const BoundsRow z = bounds_row(lines, triclinic, triclinic ? "zlo zhi yz" : "zlo zhi");
  const double xy = x.tilt, xz = y.tilt, yz = z.tilt;
  const double xlo = x.lo - std::min({0.0, xy, xz, xy + xz});
  const double xhi = x.hi - std::max({0.0, xy, xz, xy + xz});
  const double ylo = y.lo - std::min(0.0, yz);
  const double yhi = y.hi - std::max(0.0, yz);
  check_extent(*lines, "x", xlo, xhi);
  check_extent(*lines, "y", ylo, yhi);
  check_extent(*lines, "z", z.lo, z.hi);
  return TriclinicBox(Vec3(xlo, ylo, z.lo), xhi - xlo, yhi - ylo, z.hi - z.lo, xy, xz, yz);
}

std::vector<std::string> read_columns(const DumpLines& lines,
                                      const std::vector<std::string_view>& words) {
  if (words.empty()) lines.fail("ATOMS: no column names");
  std::vector<std::string> columns(words.begin(), words.end());
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (std::find(columns.begin(), columns.begin() + static_cast<std::ptrdiff_t>(k), columns[k]) !=
        columns.begin() + static_cast<std::ptrdiff_t>(k)) {
      lines.fail(fmt::format("ATOMS: duplicate column '{}'", columns[k]));
    }
  }
  return columns;
}

std::vector<double> read_row(DumpLines* lines, const std::vector<std::string>& columns,
                             std::size_t row, std::size_t rows) {
  if (!lines->next()) lines->fail(fmt::format("ATOMS: only {} of {} rows", row, rows));
  if (lines->item()) {
    lines->fail(fmt::format("ATOMS: expected {} rows, found this ITEM line after {}", rows, row));
  }
  const std::vector<std::string_view> fields = lines->fields();
  if (fields.size() != columns.size()) {
    lines->fail(fmt::format("ATOMS: expected {} values (one per column), got {}", columns.size(),
                            fields.size()));
  }
  std::vector<double> values(fields.size());
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const auto value = parse_whole<double>(fields[k]);
    if (!value) {
      lines->fail(
          fmt::format("ATOMS: column '{}' value '{}' is not a number", columns[k], fields[k]));
    }
    values[k] = *value;
  }
  return values;
}

// Reads the snapshot whose first line is the current one.
DumpSnapshot read_snapshot(DumpLines* lines) {
  skip_optional_items(lines);
  if (!item_is(lines->item(), {"TIMESTEP"})) {
    lines->fail(fmt::format("expected 'ITEM: TIMESTEP', got '{}'", trim(lines->text())));
  }
  DumpSnapshot snapshot;
  snapshot.timestep = single_number<long>(lines, "TIMESTEP");
  expect_item(lines, {"NUMBER", "OF", "ATOMS"});
  const long atoms = single_number<long>(lines, "NUMBER OF ATOMS");
  if (atoms < 0) lines->fail(fmt::format("NUMBER OF ATOMS: {} is negative", atoms));
  snapshot.box = read_box(lines, expect_item(lines, {"BOX", "BOUNDS"}));
  snapshot.columns = read_columns(*lines, expect_item(lines, {"ATOMS"}));
  const auto rows = static_cast<std::size_t>(atoms);
  snapshot.rows.reserve(rows);
  for (std::size_t row = 0; row < rows; ++row) {
    snapshot.rows.push_back(read_row(lines, snapshot.columns, row, rows));
  }
  return snapshot;
}

void append_row(fmt::memory_buffer* buf, const Particles& p, std::size_t i) {
  fmt::format_to(std::back_inserter(*buf), "{} {}", p.id[i], p.type[i]);
  for (const std::vector<double>* column :
       {&p.radius, &p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
        &p.tx, &p.ty, &p.tz}) {
    fmt::format_to(std::back_inserter(*buf), " {:.17g}", (*column)[i]);
  }
  buf->push_back('\n');
}

}  // namespace

int DumpSnapshot::column(const std::string& name) const {
  const auto found = std::find(columns.begin(), columns.end(), name);
  return found == columns.end() ? -1 : static_cast<int>(found - columns.begin());
}

double DumpSnapshot::value(std::size_t row, const std::string& name) const {
  const int k = column(name);
  if (k < 0) throw std::out_of_range(fmt::format("dump snapshot has no column '{}'", name));
  return rows.at(row).at(static_cast<std::size_t>(k));
}

void write_lammps_dump(std::ostream& out, long timestep, const Particles& p,
                       const TriclinicBox& box) {
  const Vec3& lo = box.lo();
  const double xy = box.xy(), xz = box.xz(), yz = box.yz();
  fmt::memory_buffer buf;
  auto to = std::back_inserter(buf);
  fmt::format_to(to, "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n", timestep, p.size());
  fmt::format_to(to, "ITEM: BOX BOUNDS xy xz yz pp pp pp\n");
  fmt::format_to(to, "{:.17g} {:.17g} {:.17g}\n", lo[0] + std::min({0.0, xy, xz, xy + xz}),
                 lo[0] + box.lx() + std::max({0.0, xy, xz, xy + xz}), xy);
  fmt::format_to(to, "{:.17g} {:.17g} {:.17g}\n", lo[1] + std::min(0.0, yz),
                 lo[1] + box.ly() + std::max(0.0, yz), xz);
  fmt::format_to(to, "{:.17g} {:.17g} {:.17g}\n", lo[2], lo[2] + box.lz(), yz);
  fmt::format_to(to, "ITEM: ATOMS {}\n", kAtomColumns);
  // Rows by label (as dump_modify sort id): the engine reorders particles at every neighbour
  // build, and readers expect a particle on the same row in every snapshot.
  for (std::size_t i : p.indices_by_id()) append_row(&buf, p, i);
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
}

std::vector<DumpSnapshot> parse_lammps_dump(std::istream& in, const std::string& name_for_errors) {
  DumpLines lines(in, name_for_errors);
  std::vector<DumpSnapshot> snapshots;
  while (lines.next()) snapshots.push_back(read_snapshot(&lines));
  if (snapshots.empty()) lines.fail_file("no snapshots");
  return snapshots;
}

std::vector<DumpSnapshot> read_lammps_dump(const std::string& path) {
  std::ifstream in = engine::internal::open_for_reading(path, "dump file");
  return parse_lammps_dump(in, path);
}

}  // namespace flowarrest
