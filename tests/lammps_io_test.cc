#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/box.h"
#include "engine/lammps_data.h"
#include "engine/lammps_dump.h"
#include "engine/particles.h"

namespace flowarrest {
namespace {

double sphere_mass(double radius, double density) {
  return 4.0 * std::numbers::pi / 3.0 * radius * radius * radius * density;
}

SystemState parse_data(const std::string& text, const std::string& name = "test.lmp") {
  std::istringstream in(text);
  return parse_lammps_data(in, name);
}

std::vector<DumpSnapshot> parse_dump(const std::string& text,
                                     const std::string& name = "test.dump") {
  std::istringstream in(text);
  return parse_lammps_dump(in, name);
}

// The message of the DataFileError that parse throws, or "" (with a test failure) if none.
template <typename Parse>
std::string error_message(Parse parse) {
  try {
    parse();
  } catch (const DataFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no DataFileError thrown";
  return "";
}

// Checks the message shape every reader error shares: one line, "<file>:<line>: " (or
// "<file>: " when line is 0) and the given fragments.
void expect_error_shape(const std::string& message, const std::string& file, int line,
                        const std::vector<std::string>& fragments) {
  const std::string prefix = line > 0 ? fmt::format("{}:{}: ", file, line) : file + ": ";
  EXPECT_EQ(message.rfind(prefix, 0), 0u) << "expected prefix '" << prefix << "' in: " << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const std::string& fragment : fragments) {
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "'" << fragment << "' missing from: " << message;
  }
}

// text with the first occurrence of from replaced by to.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the fixture";
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

void expect_data_error(const std::string& text, int line,
                       const std::vector<std::string>& fragments) {
  const std::string message = error_message([&] { parse_data(text, "bad.lmp"); });
  expect_error_shape(message, "bad.lmp", line, fragments);
}

void expect_dump_error(const std::string& text, int line,
                       const std::vector<std::string>& fragments) {
  const std::string message = error_message([&] { parse_dump(text, "bad.dump"); });
  expect_error_shape(message, "bad.dump", line, fragments);
}

// ---------------------------------------------------------------------------------------------
// Data files: accepted input

// Written by LAMMPS (29 Sep 2021) write_data, atom_style sphere, from a prism region; the
// Velocities section is in a different order from Atoms, as LAMMPS writes it per processor.
constexpr const char* kLammpsWrittenData =
    R"(LAMMPS data file via write_data, version 29 Sep 2021, timestep = 5

3 atoms
2 atom types

0.5 4.5 xlo xhi
-1 3 ylo yhi
0 5 zlo zhi
0.7 -0.4 0.3 xy xz yz

Atoms # sphere

3 1 1 1.909859317102744 1.9882393455818987 0.49593951739824194 2.4613417477103616 0 0 0
1 1 0.9 1.909859317102744 1.0282816104193095 1.0885071494200296 0.9356401414921731 0 0 0
2 2 1.1 1.9098593171027438 2.9739332916010826 2.0379710386361154 3.9697997669318443 0 0 0

Velocities

3 -0.23521308836202787 -0.08120965203516074 -0.7731650457927658 0 0 0
1 0.5656322083861995 1.7701429884005906 -1.2871971701565432 0.1 -0.2 0.3
2 -0.521334167978357 0.7594207727223155 -0.6040046613631271 0 0 0
)";

TEST(LammpsData, ReadsLammpsWrittenTriclinicFileSortedById) {
  const SystemState s = parse_data(kLammpsWrittenData);
  const Particles& p = s.particles;
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.id, (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(p.type, (std::vector<int>{1, 2, 1}));
  EXPECT_EQ(p.radius, (std::vector<double>{0.45, 0.55, 0.5}));
  EXPECT_EQ(p.mass[0], sphere_mass(0.45, 1.909859317102744));
  EXPECT_EQ(p.mass[1], sphere_mass(0.55, 1.9098593171027438));
  EXPECT_EQ(p.mass[2], sphere_mass(0.5, 1.909859317102744));
  EXPECT_EQ(p.x[0], 1.0282816104193095);
  EXPECT_EQ(p.y[1], 2.0379710386361154);
  EXPECT_EQ(p.z[2], 2.4613417477103616);
  EXPECT_EQ(p.vx[0], 0.5656322083861995);
  EXPECT_EQ(p.wx[0], 0.1);
  EXPECT_EQ(p.wy[0], -0.2);
  EXPECT_EQ(p.wz[0], 0.3);
  EXPECT_EQ(p.vz[1], -0.6040046613631271);
  EXPECT_EQ(p.vy[2], -0.08120965203516074);
  EXPECT_EQ(p.wz[2], 0.0);
  EXPECT_EQ(s.box, TriclinicBox(Vec3(0.5, -1, 0), 4, 4, 5, 0.7, -0.4, 0.3));
}

TEST(LammpsData, ReadsOrthogonalFileWithCommentsBlankLinesAndImageFlags) {
  const std::string text = R"(# hand-written, header in unusual order

   -1.5 2.5 ylo yhi   # comment after values
2 atom types
0 4 xlo xhi

# a comment line between header lines
0.0 6.0e0 zlo zhi
2 atoms

Masses

1 1.0
2 8.0   # ignored: per-atom density decides the mass

Atoms # sphere

2 2 2.0 0.5   3.0 -1.0 5.5   1 -2 0   # image flags are not applied

1 1 +1.0 1.909859317102744 0.25 0.5 0.75 0 0 0

Velocities

2 1e-3 -2e-3 3e-3 0.5 0.25 -0.125
1 0 0 0 0 0 0
)";
  const SystemState s = parse_data(text);
  const Particles& p = s.particles;
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.id, (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(p.type, (std::vector<int>{1, 2}));
  EXPECT_EQ(p.radius, (std::vector<double>{0.5, 1.0}));
  EXPECT_EQ(p.mass[0], sphere_mass(0.5, 1.909859317102744));
  EXPECT_EQ(p.mass[1], sphere_mass(1.0, 0.5));
  EXPECT_EQ(p.x[1], 3.0);
  EXPECT_EQ(p.y[1], -1.0);
  EXPECT_EQ(p.z[1], 5.5);
  EXPECT_EQ(p.vx[1], 1e-3);
  EXPECT_EQ(p.vy[1], -2e-3);
  EXPECT_EQ(p.wz[1], -0.125);
  EXPECT_EQ(p.vx[0], 0.0);
  EXPECT_EQ(s.box, TriclinicBox(Vec3(0, -1.5, 0), 4, 4, 6, 0, 0, 0));
}

TEST(LammpsData, ReadsTriclinicFileWithoutImageFlagsOrVelocities) {
  const std::string text =
      "title\r\n"
      "2 atoms\r\n1 atom types\r\n"
      "0 10 xlo xhi\r\n0 8 ylo yhi\r\n0 6 zlo zhi\r\n-2.5 1.25 -0.75 xy xz yz\r\n"
      "\r\nAtoms\r\n\r\n"
      "7 1 1.1 1.909859317102744 9.5 7.5 5.5\r\n"
      "3 1 0.9 1.909859317102744 0.10000000000000001 0.2 0.3\r\n";
  const SystemState s = parse_data(text);
  const Particles& p = s.particles;
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.id, (std::vector<std::int64_t>{3, 7}));
  EXPECT_EQ(p.x[0], 0.1);
  EXPECT_EQ(p.z[1], 5.5);
  EXPECT_EQ(p.radius[1], 0.55);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(p.vx[i], 0.0);
    EXPECT_EQ(p.wy[i], 0.0);
    EXPECT_EQ(p.fx[i], 0.0);
  }
  EXPECT_EQ(s.box, TriclinicBox(Vec3::Zero(), 10, 8, 6, -2.5, 1.25, -0.75));
}

TEST(LammpsData, ZeroAtomsNeedNoAtomsSection) {
  const SystemState s = parse_data(
      "t\n0 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n"
      "0 1 zlo zhi\n");
  EXPECT_EQ(s.particles.size(), 0u);
}

TEST(LammpsData, ReadsFromDisk) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "flowarrest_lammps_io_test.data";
  {
    std::ofstream out(path);
    out << kLammpsWrittenData;
  }
  const SystemState s = read_lammps_data(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(s.particles.size(), 3u);
}

// ---------------------------------------------------------------------------------------------
// Data files: rejected input

// A valid file whose lines are numbered: 1 title, 3-4 counts, 6-9 box, 11 Atoms, 13-14 atoms,
// 16 Velocities, 18-19 velocities.
std::string valid_data(const std::string& atom_1 = "1 1 1.0 1.9 0.5 0.5 0.5",
                       const std::string& velocity_2 = "2 0 0 0 0 0 0") {
  return "title\n\n2 atoms\n2 atom types\n\n"
         "0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n0.5 0 0 xy xz yz\n\n"
         "Atoms # sphere\n\n" +
         atom_1 + "\n2 2 1.0 1.9 1.5 1.5 1.5\n\nVelocities\n\n1 0 0 0 0 0 0\n" + velocity_2 + "\n";
}

TEST(LammpsDataErrors, ValidFixtureParses) {
  EXPECT_EQ(parse_data(valid_data()).particles.size(), 2u);
}

TEST(LammpsDataErrors, UnreadableFile) {
  const std::string missing = "no_such_dir/no_such_file.lmp";
  expect_error_shape(error_message([&] { read_lammps_data(missing); }), missing, 0,
                     {"cannot open"});
  const std::string directory = std::filesystem::temp_directory_path().string();
  expect_error_shape(error_message([&] { read_lammps_data(directory); }), directory, 0,
                     {"directory"});
}

TEST(LammpsDataErrors, ColumnCountMessageIsExact) {
  std::string text =
      "t\n2 atoms\n1 atom types\n0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n\n"
      "Atoms # sphere\n\n1 1 1 1 0 0 0\n\n\n\n1 1 1 1 0\n";
  EXPECT_EQ(error_message([&] { parse_data(text, "data.lmp"); }),
            "data.lmp:14: Atoms: expected 7 or 10 columns (atom-ID atom-type diameter density x y "
            "z [ix iy iz]), got 5");
}

TEST(LammpsDataErrors, EmptyFile) { expect_data_error("", 0, {"empty"}); }

TEST(LammpsDataErrors, MissingHeaderLines) {
  expect_data_error("t\n1 atom types\n0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n", 0,
                    {"missing", "'atoms'"});
  expect_data_error("t\n0 atoms\n1 atom types\n0 4 xlo xhi\n0 4 zlo zhi\n", 0,
                    {"missing", "'ylo yhi'"});
  expect_data_error("t\n0 atoms\n0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\nAtoms\n", 0,
                    {"missing", "'atom types'"});
}

TEST(LammpsDataErrors, EmptyBox) {
  expect_data_error(replaced(valid_data(), "0 4 ylo", "4 4 ylo"), 7,
                    {"ylo yhi", "yhi (4) must be greater than ylo (4)"});
  expect_data_error(replaced(valid_data(), "0 4 zlo", "5 4 zlo"), 8, {"zlo zhi", "zhi"});
}

TEST(LammpsDataErrors, HeaderValues) {
  expect_data_error(replaced(valid_data(), "0 4 xlo", "0 4a xlo"), 6,
                    {"xlo xhi", "xhi '4a' is not a number"});
  expect_data_error(replaced(valid_data(), "0 4 xlo", "4 xlo"), 6,
                    {"xlo xhi", "expected 2 numbers", "got 1"});
  expect_data_error(replaced(valid_data(), "2 atoms", "2.5 atoms"), 3,
                    {"atoms", "count '2.5' is not an integer"});
  expect_data_error(replaced(valid_data(), "0.5 0 0 xy", "0.5 0 inf xy"), 9,
                    {"xy xz yz", "yz", "not finite"});
  expect_data_error(replaced(valid_data(), "2 atom types", "0 atom types"), 4,
                    {"atom types", "count must be >= 1"});
  expect_data_error("t\n2 atoms\n3 atoms\n", 3, {"atoms", "duplicate", "line 2"});
}

TEST(LammpsDataErrors, UnsupportedHeaderKeyword) {
  expect_data_error(replaced(valid_data(), "2 atom types", "0 bonds"), 4,
                    {"unsupported header keyword 'bonds'"});
  expect_data_error(replaced(valid_data(), "2 atom types", "2 extra bond per atom"), 4,
                    {"'extra bond per atom'"});
  expect_data_error("t\n2 3\n", 2, {"no keyword"});
}

TEST(LammpsDataErrors, Sections) {
  expect_data_error(replaced(valid_data(), "Atoms # sphere", "Atoms # atomic"), 11,
                    {"Atoms", "'# atomic'", "sphere"});
  expect_data_error(replaced(valid_data(), "Velocities", "Bonds"), 16,
                    {"unsupported section 'Bonds'"});
  expect_data_error(valid_data() + "\nAtoms\n", 21, {"Atoms", "duplicate section", "line 11"});
  expect_data_error("t\n2 atoms\n1 atom types\n0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n", 0,
                    {"no Atoms section", "line 2 declares 2 atoms"});
  expect_data_error(valid_data() + "\nMasses\n\n1 1.0 2.0\n", 23, {"Masses", "expected 2 columns"});
  expect_data_error(valid_data() + "\nMasses\n\n3 1.0\n", 23, {"Masses", "atom-type 3"});
}

TEST(LammpsDataErrors, NonNumericAtomFields) {
  expect_data_error(valid_data("1 1 abc 1.9 0.5 0.5 0.5"), 13,
                    {"Atoms", "diameter 'abc' is not a number"});
  expect_data_error(valid_data("1.0 1 1.0 1.9 0.5 0.5 0.5"), 13,
                    {"Atoms", "atom-ID '1.0' is not an integer"});
  expect_data_error(valid_data("1 one 1.0 1.9 0.5 0.5 0.5"), 13, {"Atoms", "atom-type 'one'"});
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 0.5 0.5 0 0.5 0"), 13,
                    {"Atoms", "iy '0.5' is not an integer"});
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 0.5 0.5", "2 0 0x1 0 0 0 0"), 19,
                    {"Velocities", "vy '0x1' is not a number"});
}

TEST(LammpsDataErrors, NonFiniteAndOutOfRangeNumbers) {
  expect_data_error(valid_data("1 1 1.0 1.9 nan 0.5 0.5"), 13, {"Atoms", "x 'nan' is not finite"});
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 -inf 0.5"), 13, {"Atoms", "y '-inf'"});
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 0.5 1e400"), 13,
                    {"Atoms", "z '1e400' is outside the range"});
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 0.5 0.5", "2 0 0 0 0 0 inf"), 19,
                    {"Velocities", "omegaz 'inf' is not finite"});
}

TEST(LammpsDataErrors, NonPositiveDiameterOrDensity) {
  expect_data_error(valid_data("1 1 0 1.9 0.5 0.5 0.5"), 13, {"Atoms", "diameter must be > 0"});
  expect_data_error(valid_data("1 1 1.0 -1.9 0.5 0.5 0.5"), 13, {"Atoms", "density must be > 0"});
  expect_data_error(valid_data("0 1 1.0 1.9 0.5 0.5 0.5"), 13, {"Atoms", "atom-ID must be >= 1"});
}

TEST(LammpsDataErrors, AtomTypeOutOfRange) {
  expect_data_error(valid_data("1 3 1.0 1.9 0.5 0.5 0.5"), 13,
                    {"Atoms", "atom-type 3 outside 1..2", "line 4"});
  expect_data_error(valid_data("1 0 1.0 1.9 0.5 0.5 0.5"), 13, {"Atoms", "atom-type 0"});
}

TEST(LammpsDataErrors, ColumnCounts) {
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 0.5 0.5 0"), 13,
                    {"Atoms", "expected 7 or 10 columns", "got 8"});
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 0.5 0.5", "2 0 0 0"), 19,
                    {"Velocities", "expected 7 columns", "got 4"});
}

TEST(LammpsDataErrors, DuplicateAtomId) {
  expect_data_error(valid_data("2 1 1.0 1.9 0.5 0.5 0.5"), 14,
                    {"Atoms", "duplicate atom-ID 2", "first at line 13"});
}

TEST(LammpsDataErrors, AtomCountDiffersFromHeader) {
  expect_data_error(replaced(valid_data(), "2 atoms", "3 atoms"), 11,
                    {"Atoms", "lists 2 atoms", "line 3 declares 3"});
  expect_data_error(replaced(valid_data(), "2 atoms", "1 atoms"), 11,
                    {"Atoms", "lists 2 atoms", "declares 1"});
}

TEST(LammpsDataErrors, VelocitiesMustMatchAtoms) {
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 0.5 0.5", "9 0 0 0 0 0 0"), 19,
                    {"Velocities", "atom-ID 9 is not in the Atoms section"});
  expect_data_error(valid_data("1 1 1.0 1.9 0.5 0.5 0.5", "1 0 0 0 0 0 0"), 19,
                    {"Velocities", "duplicate atom-ID 1", "first at line 18"});
  std::string text = valid_data();
  expect_data_error(text.erase(text.find("2 0 0 0 0 0 0")), 16,
                    {"Velocities", "no entry for atom-ID 2", "1 of 2"});
}

// ---------------------------------------------------------------------------------------------
// Round trips

// Values of mixed sign and magnitude, so that every printed digit matters.
Particles random_particles(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_real_distribution<double> size(0.4, 0.6);
  auto value = [&] { return unit(rng) * std::pow(10.0, static_cast<int>(rng() % 9) - 4); };
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    p.add(static_cast<std::int64_t>(3 * i + 1), 1 + static_cast<int>(i % 3), size(rng),
          kUnitDensity * (1 + 0.1 * unit(rng)), 10 * unit(rng), 10 * unit(rng), 10 * unit(rng));
  }
  for (auto* column :
       {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz}) {
    for (double& v : *column) v = value();
  }
  p.vx[0] = -0.0;
  p.fy[1] = std::numeric_limits<double>::denorm_min();
  return p;
}

void expect_box_near(const TriclinicBox& actual, const TriclinicBox& expected) {
  const double scale = expected.h().cwiseAbs().maxCoeff() + expected.lo().cwiseAbs().maxCoeff();
  EXPECT_LE((actual.lo() - expected.lo()).cwiseAbs().maxCoeff(), 1e-15 * scale);
  EXPECT_LE((actual.h() - expected.h()).cwiseAbs().maxCoeff(), 1e-15 * scale);
  EXPECT_EQ(actual.h()(1, 0), 0.0);
  EXPECT_EQ(actual.h()(2, 0), 0.0);
  EXPECT_EQ(actual.h()(2, 1), 0.0);
}

const std::vector<TriclinicBox>& test_boxes() {
  static const std::vector<TriclinicBox> boxes{
      TriclinicBox(Vec3(0.1, -2.3, 7.7), 9.1, 8.3, 7.9, 0.0, 0.0, 0.0),
      TriclinicBox(Vec3(0.1, -2.3, 7.7), 9.1, 8.3, 7.9, 3.3, 1.7, 2.9),
      TriclinicBox(Vec3(-5.0, 1.0 / 3, 0), 9.1, 8.3, 7.9, -3.3, -1.7, -2.9),
      TriclinicBox(Vec3(1e-3, 2e3, -0.7), 9.1, 8.3, 7.9, 4.9, -5.3, 0.1),
      TriclinicBox(Vec3(0, 0, 0), 9.1, 8.3, 7.9, -4.9, 2.1, -0.3),
  };
  return boxes;
}

TEST(LammpsDump, WriteReadRoundTripIsExact) {
  const Particles p = random_particles(50, 7);
  for (const TriclinicBox& box : test_boxes()) {
    std::ostringstream out;
    write_lammps_dump(out, 0, p, box);
    write_lammps_dump(out, 123456789012, p, box);
    const std::vector<DumpSnapshot> snapshots = parse_dump(out.str());
    ASSERT_EQ(snapshots.size(), 2u);
    EXPECT_EQ(snapshots[0].timestep, 0);
    EXPECT_EQ(snapshots[1].timestep, 123456789012);
    const DumpSnapshot& s = snapshots[1];
    expect_box_near(s.box, box);
    EXPECT_EQ(s.columns, (std::vector<std::string>{"id", "type", "radius", "x", "y", "z", "vx",
                                                   "vy", "vz", "omegax", "omegay", "omegaz", "fx",
                                                   "fy", "fz", "tqx", "tqy", "tqz"}));
    ASSERT_EQ(s.rows.size(), p.size());
    const std::vector<const std::vector<double>*> expected{
        &p.radius, &p.x,  &p.y,  &p.z,  &p.vx, &p.vy, &p.vz, &p.wx,
        &p.wy,     &p.wz, &p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz};
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(s.rows[i].size(), 18u);
      EXPECT_EQ(s.rows[i][0], static_cast<double>(p.id[i]));
      EXPECT_EQ(s.rows[i][1], p.type[i]);
      for (std::size_t k = 0; k < expected.size(); ++k) {
        EXPECT_EQ(s.rows[i][k + 2], (*expected[k])[i])
            << "row " << i << " column " << s.columns[k + 2];
      }
    }
    EXPECT_TRUE(std::signbit(s.value(0, "vx")));
  }
}

TEST(LammpsDump, WritesLammpsBoundingBoxConvention) {
  Particles p;
  p.add(1, 1, 0.5, 1, 0, 0, 0);
  std::ostringstream out;
  write_lammps_dump(out, 3, p, TriclinicBox(Vec3::Zero(), 10, 8, 6, 1, -2, 0.5));
  EXPECT_NE(out.str().find("ITEM: BOX BOUNDS xy xz yz pp pp pp\n-2 11 1\n0 8.5 -2\n0 6 0.5\n"),
            std::string::npos)
      << out.str();
}

// Bounds as LAMMPS writes them for xlo = 0, xhi = 10, ylo = 0, yhi = 8, z in [0, 6] and
// tilts xy = 1, xz = -2, yz = 0.5, with ITEM: UNITS and ITEM: TIME from dump_modify.
TEST(LammpsDump, InvertsTriclinicBoundingBox) {
  const std::string text =
      "ITEM: UNITS\nlj\nITEM: TIME\n0.25\nITEM: TIMESTEP\n25\nITEM: NUMBER OF ATOMS\n1\n"
      "ITEM: BOX BOUNDS xy xz yz pp pp pp\n-2 11 1\n0 8.5 -2\n0 6 0.5\n"
      "ITEM: ATOMS id x fx\n1 0.5 -nan\n";
  const std::vector<DumpSnapshot> snapshots = parse_dump(text);
  ASSERT_EQ(snapshots.size(), 1u);
  EXPECT_EQ(snapshots[0].timestep, 25);
  EXPECT_EQ(snapshots[0].box, TriclinicBox(Vec3::Zero(), 10, 8, 6, 1, -2, 0.5));
  EXPECT_EQ(snapshots[0].column("x"), 1);
  EXPECT_EQ(snapshots[0].column("y"), -1);
  EXPECT_EQ(snapshots[0].value(0, "x"), 0.5);
  EXPECT_TRUE(std::isnan(snapshots[0].value(0, "fx")));
  EXPECT_THROW(snapshots[0].value(0, "y"), std::out_of_range);
  EXPECT_THROW(snapshots[0].value(1, "x"), std::out_of_range);
}

TEST(LammpsDump, ReadsOrthogonalBounds) {
  const std::vector<DumpSnapshot> snapshots = parse_dump(
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n"
      "-1 1\n0 2.5\n1e-1 3\nITEM: ATOMS id type\n1 1\n2 2\n\n");
  ASSERT_EQ(snapshots.size(), 1u);
  EXPECT_EQ(snapshots[0].box, TriclinicBox(Vec3(-1, 0, 0.1), 2, 2.5, 3 - 0.1, 0, 0, 0));
  EXPECT_EQ(snapshots[0].rows, (std::vector<std::vector<double>>{{1, 1}, {2, 2}}));
}

// Written by LAMMPS (29 Sep 2021) for the box of kLammpsWrittenData, timestep 0.
constexpr const char* kLammpsWrittenDump = R"(ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
3
ITEM: BOX BOUNDS xy xz yz pp pp pp
9.9999999999999978e-02 5.2000000000000002e+00 6.9999999999999996e-01
-1.0000000000000000e+00 3.2999999999999998e+00 -4.0000000000000002e-01
0.0000000000000000e+00 5.0000000000000000e+00 2.9999999999999999e-01
ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz
1 1 0.45000000000000001 1 1 1 0.56563220838619954 1.7701429884005906 -1.2871971701565432 0.10000000000000001 -0.20000000000000001 0.29999999999999999 0 0 0 0 0 0
2 2 0.55000000000000004 3 2 4 -0.52133416797835697 0.75942077272231545 -0.60400466136312714 0 0 0 0 0 0 0 0 0
3 1 0.5 2 0.5 2.5 -0.23521308836202787 -0.081209652035160743 -0.77316504579276579 0 0 0 0 0 0 0 0 0
)";

TEST(LammpsDump, ReadsLammpsWrittenDump) {
  const std::vector<DumpSnapshot> snapshots = parse_dump(kLammpsWrittenDump);
  ASSERT_EQ(snapshots.size(), 1u);
  expect_box_near(snapshots[0].box, TriclinicBox(Vec3(0.5, -1, 0), 4, 4, 5, 0.7, -0.4, 0.3));
  EXPECT_EQ(snapshots[0].value(2, "vy"), -0.081209652035160743);
  EXPECT_EQ(snapshots[0].value(0, "omegax"), 0.1);
}

TEST(LammpsData, WriteReadRoundTrip) {
  const Particles p = random_particles(40, 11);
  for (const TriclinicBox& box : test_boxes()) {
    std::ostringstream out;
    write_lammps_data(out, p, box);
    const SystemState s = parse_data(out.str());
    const Particles& q = s.particles;
    ASSERT_EQ(q.size(), p.size());
    EXPECT_EQ(q.id, p.id);
    EXPECT_EQ(q.type, p.type);
    EXPECT_EQ(q.radius, p.radius);
    EXPECT_EQ(q.x, p.x);
    EXPECT_EQ(q.y, p.y);
    EXPECT_EQ(q.z, p.z);
    EXPECT_EQ(q.vx, p.vx);
    EXPECT_EQ(q.vy, p.vy);
    EXPECT_EQ(q.vz, p.vz);
    EXPECT_EQ(q.wx, p.wx);
    EXPECT_EQ(q.wy, p.wy);
    EXPECT_EQ(q.wz, p.wz);
    // Masses set from a density come back to the last bit (a start written and read back is
    // the same start).
    EXPECT_EQ(q.mass, p.mass);
    expect_box_near(s.box, box);
    if (box.lo() == Vec3::Zero()) {
      EXPECT_EQ(s.box, box);
    }
  }
}

TEST(LammpsData, WriteSortsNothingButReadSortsById) {
  Particles p;
  p.add(5, 1, 0.5, 1.0, 1, 1, 1);
  p.add(2, 1, 0.6, 1.0, 2, 2, 2);
  p.vx[0] = 0.25;
  std::ostringstream out;
  write_lammps_data(out, p, TriclinicBox::cubic(4));
  const Particles q = parse_data(out.str()).particles;
  EXPECT_EQ(q.id, (std::vector<std::int64_t>{2, 5}));
  EXPECT_EQ(q.radius, (std::vector<double>{0.6, 0.5}));
  EXPECT_EQ(q.vx, (std::vector<double>{0.0, 0.25}));
}

TEST(LammpsData, WriteRejectsUnwritableParticles) {
  Particles p;
  p.add(1, 0, 0.5, 1.0, 1, 1, 1);
  std::ostringstream out;
  EXPECT_THROW(write_lammps_data(out, p, TriclinicBox::cubic(4)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Dumps: rejected input

std::string valid_dump(const std::string& row_2 = "2 2") {
  // Lines: 1-2 timestep, 3-4 count, 5-8 bounds, 9 ATOMS, 10-11 rows.
  return "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS xy xz yz pp pp pp\n"
         "0 1 0\n0 1 0\n0 1 0\nITEM: ATOMS id type\n1 1\n" +
         row_2 + "\n";
}

TEST(LammpsDumpErrors, ValidFixtureParses) { EXPECT_EQ(parse_dump(valid_dump()).size(), 1u); }

TEST(LammpsDumpErrors, Malformed) {
  expect_dump_error("", 0, {"no snapshots"});
  expect_dump_error("ITEM: TIMESTEP\nzero\n", 2, {"TIMESTEP", "integer", "zero"});
  expect_dump_error("ITEM: NUMBER OF ATOMS\n1\n", 1, {"expected 'ITEM: TIMESTEP'"});
  expect_dump_error("ITEM: TIMESTEP\n0\nITEM: BOX BOUNDS pp pp pp\n", 3,
                    {"expected 'ITEM: NUMBER OF ATOMS'"});
  expect_dump_error(valid_dump("2"), 11, {"ATOMS", "expected 2 values", "got 1"});
  expect_dump_error(valid_dump("2 two"), 11, {"ATOMS", "column 'type' value 'two'"});
  // Line 14 is the blank last line that valid_dump appends.
  expect_dump_error(valid_dump("2 2\nITEM: TIMESTEP\n1\n"), 14, {"NUMBER OF ATOMS", "missing"});
  std::string text = valid_dump();
  expect_dump_error(text.erase(text.find("2 2")), 10, {"ATOMS", "only 1 of 2 rows"});
  expect_dump_error(replaced(valid_dump(), "\n2\n", "\n3\n"), 11, {"ATOMS", "only 2 of 3 rows"});
  expect_dump_error(replaced(valid_dump(), "\n2\n", "\n3\n") + valid_dump(), 12,
                    {"ATOMS", "expected 3 rows", "after 2"});
  expect_dump_error(replaced(valid_dump(), "ATOMS id type", "ATOMS id id"), 9,
                    {"ATOMS", "duplicate column 'id'"});
  expect_dump_error(replaced(valid_dump(), "0 1 0\n0 1 0\n0 1 0\n", "0 1\n0 1 0\n0 1 0\n"), 6,
                    {"BOX BOUNDS", "expected 3 numbers"});
  expect_dump_error(replaced(valid_dump(), "0 1 0\n", "0 x 0\n"), 6,
                    {"BOX BOUNDS", "'x' is not a finite number"});
  expect_dump_error(replaced(valid_dump(), "0 1 0\n", "0 1 2\n"), 8, {"BOX BOUNDS", "x extent"});
  expect_dump_error(replaced(valid_dump(), "xy xz yz pp pp pp", "xy xz yz pp pp"), 5,
                    {"BOX BOUNDS", "3 boundary flags"});
  expect_dump_error(replaced(valid_dump(), "\n2\n", "\n-2\n"), 4, {"NUMBER OF ATOMS", "negative"});
  expect_dump_error("ITEM: TIMESTEP\n", 1, {"TIMESTEP", "missing", "file ends here"});
}

}  // namespace
}  // namespace flowarrest
