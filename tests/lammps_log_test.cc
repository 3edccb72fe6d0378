// The thermo table of LAMMPS logs: hand-written logs in LAMMPS's layout, each failure's
// one-line message, and the real log made by bench/lammps/in.crosscheck.
#include "engine/lammps_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

#include "tests/test_support.h"

namespace flowarrest {
namespace {

ThermoTable parse(const std::string& text) {
  std::istringstream in(text);
  return parse_lammps_thermo(in, "test.log");
}

// Parsing fails with a LammpsLogError whose message is one line holding every fragment.
void expect_log_error(const std::string& text, std::initializer_list<std::string> fragments) {
  try {
    parse(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const LammpsLogError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& fragment : fragments) {
      EXPECT_NE(message.find(fragment), std::string::npos)
          << "'" << fragment << "' missing from: " << message;
    }
  }
}

// The layout of a LAMMPS 2021 log around a run: the echoed input, the memory line, the
// header, rows (a warning among them), and the statistics after "Loop time".
const std::string kPreamble =
    "LAMMPS (29 Sep 2021 - Update 2)\n"                                   // 1
    "thermo_style    custom step time lx v_z\n"                           // 2
    "run             200\n"                                               // 3
    "Per MPI rank memory allocation (min/avg/max) = 11.2 | 11.2 | 11.2 Mbytes\n";  // 4
const std::string kFirstRun =
    "Step Time Lx v_z \n"                                                 // 5
    "       0 0 12.5 0 \n"                                                // 6
    "     100 4.5 12.25 1.5 \n"                                           // 7
    "WARNING: Dangerous builds (src/neighbor.cpp:123)\n"                  // 8
    "     200 9 12.0 3.25 \n"                                             // 9
    "Loop time of 0.03 on 1 procs for 200 steps with 2000 atoms\n"        // 10
    "\n"                                                                  // 11
    "Neighbor list builds = 0\n";                                         // 12

TEST(LammpsLog, ReadsTheThermoTable) {
  const ThermoTable t = parse(kPreamble + kFirstRun);
  EXPECT_EQ(t.source, "test.log");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"Step", "Time", "Lx", "v_z"}));
  EXPECT_EQ(t.header_line, 5);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[1], (std::vector<double>{100, 4.5, 12.25, 1.5}));
  EXPECT_EQ(t.rows[2], (std::vector<double>{200, 9, 12.0, 3.25}));
  EXPECT_EQ(t.lines, (std::vector<long>{6, 7, 9}));
  EXPECT_EQ(t.column("v_z", "why"), 3u);
}

TEST(LammpsLog, ConcatenatesRunsAndDropsTheRepeatedStep) {
  // The second run starts with the step the first ended on; its first row is dropped.
  const std::string second =
      "run 100\n"                                                         // 13
      "Per MPI rank memory allocation (min/avg/max) = 11.2 Mbytes\n"      // 14
      "Step Time Lx v_z \n"                                               // 15
      "     200 9 12.0 3.5 \n"                                            // 16
      "     300 13.5 11.75 4 \n"                                          // 17
      "Loop time of 0.02 on 1 procs for 100 steps with 2000 atoms\n";     // 18
  const ThermoTable t = parse(kPreamble + kFirstRun + second);
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(t.rows[2][3], 3.25) << "the first run's row of step 200 is kept";
  EXPECT_EQ(t.rows[3], (std::vector<double>{300, 13.5, 11.75, 4}));
  EXPECT_EQ(t.lines.back(), 17);
  EXPECT_EQ(t.header_line, 5);
}

TEST(LammpsLog, RunsWithOtherColumnsAreRefused) {
  const std::string second = "Step Time Ly v_z \n     200 9 12 3 \nLoop time of 0.02\n";
  expect_log_error(kPreamble + kFirstRun + second,
                   {"test.log:13:", "differs from the first run's (line 5", "Step Time Ly v_z"});
}

TEST(LammpsLog, ANonNumericValueNamesLineAndColumn) {
  std::string text = kPreamble + kFirstRun;
  text.replace(text.find("12.25"), 5, "12.2x");
  expect_log_error(text, {"test.log:7:", "column 'Lx'", "'12.2x' is not a number"});
}

TEST(LammpsLog, NanIsANumber) {
  // A diverged run is judged (as failed), not refused.
  std::string text = kPreamble + kFirstRun;
  text.replace(text.find("12.25"), 5, "-nan");
  EXPECT_TRUE(std::isnan(parse(text).rows[1][2]));
}

TEST(LammpsLog, ARowOfTheWrongLengthIsRefused) {
  std::string text = kPreamble + kFirstRun;
  text.replace(text.find(" 1.5 "), 5, " ");
  expect_log_error(text, {"test.log:7:", "row of 4 values", "line 5", "got 3"});
}

TEST(LammpsLog, StepsMustIncrease) {
  std::string text = kPreamble + kFirstRun;
  text.replace(text.find("     200 9"), 10, "      50 9");
  expect_log_error(text, {"test.log:9:", "column 'Step'", "50 does not follow step 100"});
}

TEST(LammpsLog, ALogEndingInsideARunIsRefused) {
  const std::string text = kPreamble + kFirstRun.substr(0, kFirstRun.find("Loop"));
  expect_log_error(text, {"test.log:", "ends inside the run", "line 5", "Loop time"});
}

TEST(LammpsLog, AnErrorLineIsRefused) {
  const std::string text = kPreamble + "Step Time Lx v_z\n 0 0 1 0\n"
                                       "ERROR: Lost atoms: original 2000 current 1999\n";
  expect_log_error(text, {"test.log:7:", "LAMMPS stopped with: ERROR: Lost atoms"});
}

TEST(LammpsLog, ALogWithoutATableIsRefused) {
  expect_log_error(kPreamble, {"test.log:", "no thermo table"});
}

TEST(LammpsLog, AMissingColumnNamesFileLineAndColumn) {
  const ThermoTable t = parse(kPreamble + kFirstRun);
  try {
    t.column("c_vir[1]", "the contact stress");
    ADD_FAILURE() << "no error";
  } catch (const LammpsLogError& e) {
    EXPECT_STREQ(e.what(),
                 "test.log:5: no column 'c_vir[1]' in the thermo header (the contact stress)");
  }
}

TEST(LammpsLog, AnUnreadableFileIsNamed) {
  try {
    read_lammps_thermo("/nonexistent/log.lammps");
    ADD_FAILURE() << "no error";
  } catch (const LammpsLogError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/log.lammps: cannot open"), std::string::npos)
        << e.what();
  }
}

// The real log of tests/lammps/make_crosscheck_log.sh: every row between its header and
// "Loop time", with LAMMPS's own numbers.
TEST(LammpsLog, ReadsARealCrossCheckLog) {
  const std::string path = testing::source_path("tests/lammps/log.crosscheck");
  const ThermoTable t = read_lammps_thermo(path);
  EXPECT_EQ(t.columns.size(), 16u);
  EXPECT_EQ(t.columns[0], "Step");
  EXPECT_EQ(t.columns[15], "v_z");
  // Thermo every 250 steps for 50000 steps.
  ASSERT_EQ(t.rows.size(), 201u);
  EXPECT_EQ(t.rows.front()[2], 17.453675279124141);  // Lx of the random start
  EXPECT_EQ(t.rows.back()[0], 50000);
  EXPECT_EQ(t.rows.back()[1], 2256.9867895723683);   // 1000 t_c
  EXPECT_EQ(t.rows.back()[14], 0.59250535785998615);  // v_phi
  EXPECT_EQ(t.rows.back()[15], 4.0640000000000001);   // v_z
}

}  // namespace
}  // namespace flowarrest
