#include "engine/run_config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <variant>

#include "engine/json_object_reader.h"
#include "engine/version.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFile = "configs/example.json";

RunConfig parse(const std::string& text) { return parse_run_config(text, kFile); }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The ConfigError that parsing `text` throws; a test failure (and an empty error) if none.
ConfigError parse_error(const std::string& text) {
  try {
    parse(text);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError for: " << text;
  return ConfigError("", "", "");
}

TEST(RunConfig, EmptyObjectGivesEveryDefault) {
  const RunConfig c = parse("{}");
  ASSERT_TRUE(std::holds_alternative<RandomStartSpec>(c.start));
  const auto& start = std::get<RandomStartSpec>(c.start);
  EXPECT_EQ(start.n, 1000);
  EXPECT_EQ(start.seed, 1u);
  EXPECT_DOUBLE_EQ(start.phi, 0.1);
  EXPECT_DOUBLE_EQ(start.diameter_min, 0.9);
  EXPECT_DOUBLE_EQ(start.diameter_max, 1.1);
  EXPECT_DOUBLE_EQ(c.contact.k_n, 1.0);
  EXPECT_DOUBLE_EQ(c.contact.k_t, 1.0);
  EXPECT_DOUBLE_EQ(c.contact.nu_n, 0.5);
  EXPECT_DOUBLE_EQ(c.contact.nu_t, 0.25);
  EXPECT_DOUBLE_EQ(c.contact.mu_s, 0.3);
  EXPECT_EQ(c.contact.contact_velocity, ContactVelocity::kFull);
  EXPECT_DOUBLE_EQ(c.dt_tc, 0.02);
  EXPECT_DOUBLE_EQ(c.skin, 0.2);
  EXPECT_TRUE(std::holds_alternative<FixedCell>(c.protocol));
  EXPECT_EQ(c.steps, 10000);
  EXPECT_EQ(c.sample_every, 100);
  EXPECT_EQ(c.dump_every, 0);
}

TEST(RunConfig, TimeStepIsDtTcTimesTheCollisionTime) {
  EXPECT_DOUBLE_EQ(parse("{}").dt(), 0.02 * collision_time(ContactParams{}));
  const RunConfig stiff = parse(R"({"dt_tc": 0.05, "contact": {"k_n": 100, "nu_n": 2}})");
  EXPECT_DOUBLE_EQ(stiff.dt(), 0.05 * collision_time(stiff.contact));
  EXPECT_LT(stiff.dt(), parse("{}").dt());
}

TEST(RunConfig, ShearProtocolWithoutRateUsesTheDefaultRate) {
  const RunConfig c = parse(R"({"protocol": {"kind": "shear_rate"}})");
  ASSERT_TRUE(std::holds_alternative<RateControlledShear>(c.protocol));
  EXPECT_DOUBLE_EQ(std::get<RateControlledShear>(c.protocol).shear_rate,
                   RateControlledShear{}.shear_rate);
}

TEST(RunConfig, GivenValuesOverrideDefaults) {
  const RunConfig c = parse(R"({
    "N": 64, "seed": 9,
    "start": {"kind": "random", "phi": 0.25, "diameter_min": 1.0, "diameter_max": 1.4},
    "contact": {"k_n": 2, "k_t": 0.5, "nu_n": 0.1, "nu_t": 0.0, "mu_s": 0.0,
                "contact_velocity": "peculiar"},
    "dt_tc": 0.01, "skin": 0.3,
    "protocol": {"kind": "shear_rate", "shear_rate": 0.02},
    "steps": 5, "sample_every": 1, "dump_every": 2})");
  const auto& start = std::get<RandomStartSpec>(c.start);
  EXPECT_EQ(start.n, 64);
  EXPECT_EQ(start.seed, 9u);
  EXPECT_DOUBLE_EQ(start.phi, 0.25);
  EXPECT_DOUBLE_EQ(start.diameter_min, 1.0);
  EXPECT_DOUBLE_EQ(start.diameter_max, 1.4);
  EXPECT_DOUBLE_EQ(c.contact.k_n, 2);
  EXPECT_DOUBLE_EQ(c.contact.k_t, 0.5);
  EXPECT_DOUBLE_EQ(c.contact.nu_n, 0.1);
  EXPECT_DOUBLE_EQ(c.contact.nu_t, 0.0);
  EXPECT_DOUBLE_EQ(c.contact.mu_s, 0.0);
  EXPECT_EQ(c.contact.contact_velocity, ContactVelocity::kPeculiar);
  EXPECT_DOUBLE_EQ(c.dt_tc, 0.01);
  EXPECT_DOUBLE_EQ(c.skin, 0.3);
  EXPECT_DOUBLE_EQ(std::get<RateControlledShear>(c.protocol).shear_rate, 0.02);
  EXPECT_EQ(c.steps, 5);
  EXPECT_EQ(c.sample_every, 1);
  EXPECT_EQ(c.dump_every, 2);
}

// parse(to_json(c)) must describe the same run: the resolved config written next to results
// reproduces the run it came from.
void expect_round_trip(const std::string& text) {
  const json resolved = to_json(parse(text));
  EXPECT_EQ(resolved.at("engine_version"), kEngineVersion);
  EXPECT_EQ(to_json(parse(resolved.dump())), resolved) << "from: " << text;
}

TEST(RunConfig, ResolvedJsonRoundTrips) {
  expect_round_trip("{}");
  expect_round_trip(read_text(testing::source_path("configs/demo.json")));
  expect_round_trip(read_text(testing::source_path("configs/nve_gas.json")));
  expect_round_trip(R"({"contact": {"contact_velocity": "peculiar", "mu_s": 0.7},
                        "protocol": {"kind": "shear_rate", "shear_rate": 0.1}, "dump_every": 7})");
  expect_round_trip(R"({"start": {"kind": "data_file", "path": "data/start.data"}})");
}

TEST(RunConfig, EngineVersionIsAcceptedOnInput) {
  EXPECT_NO_THROW(parse(R"({"engine_version": "0.0.0-other", "steps": 3})"));
}

TEST(RunConfig, DataFilePathIsResolvedAgainstTheConfigDirectory) {
  const RunConfig c = parse_run_config(
      R"({"start": {"kind": "data_file", "path": "../data/start.data"}})", "runs/a/run.json");
  ASSERT_TRUE(std::holds_alternative<DataFileStart>(c.start));
  const fs::path path = std::get<DataFileStart>(c.start).path;
  EXPECT_TRUE(path.is_absolute()) << path;
  EXPECT_EQ(path, fs::current_path() / "runs/data/start.data");
}

TEST(RunConfig, DataFilePathNextToABareConfigNameIsRelativeToTheWorkingDirectory) {
  const RunConfig c =
      parse_run_config(R"({"start": {"kind": "data_file", "path": "start.data"}})", "run.json");
  EXPECT_EQ(fs::path(std::get<DataFileStart>(c.start).path), fs::current_path() / "start.data");
}

TEST(RunConfig, AbsoluteDataFilePathIsKept) {
  const fs::path absolute = fs::temp_directory_path() / "start.data";
  const json config = {{"start", {{"kind", "data_file"}, {"path", absolute.string()}}}};
  const RunConfig c = parse_run_config(config.dump(), "runs/run.json");
  EXPECT_EQ(fs::path(std::get<DataFileStart>(c.start).path), absolute);
}

TEST(RunConfig, MalformedJsonIsOneLineWithoutField) {
  const ConfigError e = parse_error("{\n  \"N\": 10,\n}\n");
  const std::string message = e.what();
  EXPECT_EQ(e.field(), "");
  EXPECT_EQ(e.file(), kFile);
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.rfind(std::string(kFile) + ": ", 0), 0u) << message;
  EXPECT_NE(message.find("malformed JSON"), std::string::npos) << message;
  EXPECT_EQ(message.find("field '"), std::string::npos) << message;
}

TEST(RunConfig, LoadNamesAMissingFile) {
  const std::string missing = (testing::scratch_dir("run_config_missing") / "none.json").string();
  try {
    load_run_config(missing);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), missing);
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

TEST(RunConfig, LoadAnchorsDataPathAtTheConfigFile) {
  const fs::path dir = testing::scratch_dir("run_config_load");
  std::ofstream(dir / "run.json") << R"({"start": {"kind": "data_file", "path": "start.data"}})";
  const RunConfig c = load_run_config((dir / "run.json").string());
  EXPECT_EQ(fs::path(std::get<DataFileStart>(c.start).path), dir / "start.data");
}

struct ErrorCase {
  std::string name;   // test-name suffix
  std::string json;   // the config text
  std::string field;  // the dotted path the error must name
};

void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.name << ": " << c.json; }

class RunConfigErrorTest : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(RunConfigErrorTest, NamesFileAndFieldOnOneLine) {
  const ErrorCase& c = GetParam();
  const ConfigError e = parse_error(c.json);
  const std::string message = e.what();
  EXPECT_EQ(e.field(), c.field) << message;
  EXPECT_EQ(e.file(), kFile);
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.rfind(std::string(kFile) + ": ", 0), 0u) << message;
  EXPECT_NE(message.find("field '" + c.field + "'"), std::string::npos) << message;
}

const ErrorCase kErrorCases[] = {
    {"UnknownTopLevelField", R"({"Nn": 10})", "Nn"},
    {"UnknownNestedField", R"({"contact": {"mu": 0.3}})", "contact.mu"},
    {"UnknownStartField", R"({"start": {"phi": 0.2, "density": 1}})", "start.density"},
    {"UnknownProtocolField", R"({"protocol": {"kind": "nve", "shear_rate": 0.1}})",
     "protocol.shear_rate"},
    {"StringForNumber", R"({"dt_tc": "0.02"})", "dt_tc"},
    {"StringForNestedNumber", R"({"contact": {"k_n": "1"}})", "contact.k_n"},
    {"FloatForInteger", R"({"steps": 1.5})", "steps"},
    {"FloatForN", R"({"N": 100.5})", "N"},
    {"NumberForSection", R"({"contact": 3})", "contact"},
    {"NumberForKind", R"({"protocol": {"kind": 1}})", "protocol.kind"},
    {"NTooSmall", R"({"N": 1})", "N"},
    {"NegativeSeed", R"({"seed": -1})", "seed"},
    {"NegativeKn", R"({"contact": {"k_n": -1}})", "contact.k_n"},
    {"ZeroKn", R"({"contact": {"k_n": 0}})", "contact.k_n"},
    {"NegativeKt", R"({"contact": {"k_t": -0.5}})", "contact.k_t"},
    {"NegativeMuS", R"({"contact": {"mu_s": -0.1}})", "contact.mu_s"},
    {"NegativeNuN", R"({"contact": {"nu_n": -0.5}})", "contact.nu_n"},
    {"NegativeNuT", R"({"contact": {"nu_t": -0.5}})", "contact.nu_t"},
    {"OverdampedNuN", R"({"contact": {"k_n": 1, "nu_n": 3}})", "contact.nu_n"},
    {"ZeroDtTc", R"({"dt_tc": 0})", "dt_tc"},
    {"NegativeDtTc", R"({"dt_tc": -0.01})", "dt_tc"},
    {"HugeDtTc", R"({"dt_tc": 0.5})", "dt_tc"},
    {"ZeroSkin", R"({"skin": 0})", "skin"},
    {"NegativeSteps", R"({"steps": -1})", "steps"},
    {"ZeroSampleEvery", R"({"sample_every": 0})", "sample_every"},
    {"NegativeDumpEvery", R"({"dump_every": -1})", "dump_every"},
    {"ZeroPhi", R"({"start": {"phi": 0}})", "start.phi"},
    {"PhiAboveHalf", R"({"start": {"phi": 0.6}})", "start.phi"},
    {"ZeroDiameterMin", R"({"start": {"diameter_min": 0, "diameter_max": 1}})",
     "start.diameter_min"},
    {"DiameterMaxBelowMin", R"({"start": {"diameter_min": 1.2, "diameter_max": 1.0}})",
     "start.diameter_max"},
    {"UnknownProtocolKind", R"({"protocol": {"kind": "shear_stress"}})", "protocol.kind"},
    {"UnknownStartKind", R"({"start": {"kind": "lattice"}})", "start.kind"},
    {"UnknownContactVelocity", R"({"contact": {"contact_velocity": "affine"}})",
     "contact.contact_velocity"},
    {"NWithDataFileStart", R"({"N": 10, "start": {"kind": "data_file", "path": "a.data"}})", "N"},
    {"SeedWithDataFileStart", R"({"seed": 3, "start": {"kind": "data_file", "path": "a.data"}})", "seed"},
    {"DataFileStartWithoutPath", R"({"start": {"kind": "data_file"}})", "start.path"},
    {"DataFileStartWithEmptyPath", R"({"start": {"kind": "data_file", "path": ""}})",
     "start.path"},
    {"RandomFieldInDataFileStart",
     R"({"start": {"kind": "data_file", "path": "a.data", "phi": 0.2}})", "start.phi"},
    {"ZeroPressure", R"({"protocol": {"kind": "stress", "pressure": 0}})", "protocol.pressure"},
    // Negative ratios reverse the shear; beyond -10 they only drive a gas, as beyond +10.
    {"StressRatioBelowMinusTen", R"({"protocol": {"kind": "stress", "stress_ratio": -10.5}})",
     "protocol.stress_ratio"},
    {"UnknownCellDof", R"({"protocol": {"kind": "stress", "cell_dof": "volume"}})",
     "protocol.cell_dof"},
    {"UnknownDriveStress", R"({"protocol": {"kind": "stress", "drive_stress": "kinetic"}})",
     "protocol.drive_stress"},
    {"ZeroCellMass", R"({"protocol": {"kind": "stress", "cell_mass": 0}})", "protocol.cell_mass"},
    {"ShearRateInStress", R"({"protocol": {"kind": "stress", "shear_rate": 0.1}})",
     "protocol.shear_rate"},
    {"StepsAndDuration", R"({"steps": 10, "duration_tc": 5})", "duration_tc"},
    {"NegativeDuration", R"({"duration_tc": -5})", "duration_tc"},
    {"OutcomeWithoutStress", R"({"outcome": {"smoothing_tc": 5}})", "outcome"},
    {"UnknownOutcomeField",
     R"({"protocol": {"kind": "stress"}, "outcome": {"arest_inertial_number": 1e-5}})",
     "outcome.arest_inertial_number"},
    {"FlowFloorBelowArrest",
     R"({"protocol": {"kind": "stress"}, "outcome": {"flow_inertial_number": 1e-7}})",
     "outcome.flow_inertial_number"},
    {"StopAtArrestNotBool", R"({"protocol": {"kind": "stress"}, "outcome": {"stop_at_arrest": 1}})",
     "outcome.stop_at_arrest"},
    {"OneBlock", R"({"protocol": {"kind": "stress"}, "outcome": {"blocks": 1}})", "outcome.blocks"},
    {"NegativeCheckpointEvery", R"({"checkpoint_every": -1})", "checkpoint_every"},
    // Bounds that keep the numbers representable and the dynamics sane.
    {"PressureAboveOne", R"({"protocol": {"kind": "stress", "pressure": 2}})", "protocol.pressure"},
    {"CellMassTooSmall", R"({"protocol": {"kind": "stress", "cell_mass": 1e-6}})",
     "protocol.cell_mass"},
    {"KnTooLarge", R"({"contact": {"k_n": 1e7}})", "contact.k_n"},
    {"NTooLarge", R"({"N": 100000001})", "N"},
    {"DiameterMinTooSmall", R"({"start": {"diameter_min": 0.001, "diameter_max": 1}})",
     "start.diameter_min"},
    {"DiameterMaxTooLarge", R"({"start": {"diameter_min": 1, "diameter_max": 101}})",
     "start.diameter_max"},
    {"HugeUnsignedSteps", R"({"steps": 18446744073709551615})", "steps"},
    {"UnsignedSeedAboveLongMax", R"({"seed": 9223372036854775808})", "seed"},
    {"TooManyBlocks", R"({"protocol": {"kind": "stress"}, "outcome": {"blocks": 1001}})",
     "outcome.blocks"},
    {"BlocksBeyondInt", R"({"protocol": {"kind": "stress"}, "outcome": {"blocks": 4294967298}})",
     "outcome.blocks"},
    {"SampleEveryLargerThanTheRun", R"({"steps": 50, "sample_every": 100})", "sample_every"},
    {"SampleEveryTooLongForTheDetector",
     R"({"protocol": {"kind": "stress"}, "duration_tc": 1000, "sample_every": 1000})",
     "sample_every"},
    {"SampleEveryTooLongForASmallWindow",
     R"({"protocol": {"kind": "stress"}, "outcome": {"smoothing_tc": 4}})", "sample_every"},
    // Every value has an upper bound with a reason: nothing accepted fails when it runs.
    {"HugeStressRatio", R"({"protocol": {"kind": "stress", "stress_ratio": 1e308}})",
     "protocol.stress_ratio"},
    {"ShearStressAboveOne", R"({"protocol": {"kind": "stress", "pressure": 0.5, "stress_ratio": 3}})",
     "protocol.stress_ratio"},
    {"PressureBelowRoundOff", R"({"protocol": {"kind": "stress", "pressure": 1e-12}})",
     "protocol.pressure"},
    {"CellMassTooLarge", R"({"protocol": {"kind": "stress", "cell_mass": 1e7}})",
     "protocol.cell_mass"},
    {"MuSTooLarge", R"({"contact": {"mu_s": 1e3}})", "contact.mu_s"},
    {"KtMuchStifferThanKn", R"({"contact": {"k_t": 11}})", "contact.k_t"},
    {"OverdampedNuT", R"({"contact": {"nu_t": 3}})", "contact.nu_t"},
    {"DiameterSpreadTooWide", R"({"start": {"diameter_min": 0.1, "diameter_max": 1.5}})",
     "start.diameter_max"},
    {"SkinAboveADiameter", R"({"skin": 2})", "skin"},
    {"DtTcBelowRoundOff", R"({"dt_tc": 1e-9})", "dt_tc"},
    {"ShearRateTooFast", R"({"protocol": {"kind": "shear_rate", "shear_rate": -2}})",
     "protocol.shear_rate"},
    {"StepsBeyondExactDoubles", R"({"steps": 10000000000000000})", "steps"},
    {"DurationBeyondExactDoubles", R"({"duration_tc": 1e300})", "duration_tc"},
    {"ArrestThresholdAboveOne", R"({"protocol": {"kind": "stress"}, "outcome": {"arrest_inertial_number": 2}})",
     "outcome.arrest_inertial_number"},
    {"SmoothingTooLong", R"({"protocol": {"kind": "stress"}, "outcome": {"smoothing_tc": 1e300}})",
     "outcome.smoothing_tc"},
    {"ConfirmationTooLong", R"({"protocol": {"kind": "stress"}, "outcome": {"confirmation_tc": 1e300}})",
     "outcome.confirmation_tc"},
    {"SteadyToleranceAboveTwo", R"({"protocol": {"kind": "stress"}, "outcome": {"steady_tolerance": 3}})",
     "outcome.steady_tolerance"},
    {"PhiTooDilute", R"({"start": {"phi": 1e-6}})", "start.phi"},
    {"NullForANumber", R"({"contact": {"mu_s": null}})", "contact.mu_s"},
    {"NullForAKind", R"({"start": {"kind": null}})", "start.kind"},
    // A value or key the user typed with a line break must not break the message in two.
    {"NewlineInValue", R"({"contact": {"contact_velocity": "ful\nl"}})",
     "contact.contact_velocity"},
    {"NewlineInKind", R"({"start": {"kind": "data\nfile"}})", "start.kind"},
};

INSTANTIATE_TEST_SUITE_P(RunConfigErrors, RunConfigErrorTest, ::testing::ValuesIn(kErrorCases),
                         [](const ::testing::TestParamInfo<ErrorCase>& info) {
                           return info.param.name;
                         });

TEST(RunConfig, StressProtocolAndOutcomeRoundTrip) {
  const RunConfig c = parse(R"({"protocol": {"kind": "stress", "pressure": 1e-5, "stress_ratio": 0.35,
      "cell_dof": "all", "drive_stress": "contact", "cell_mass": 0.207},
      "outcome": {"arrest_inertial_number": 2e-6, "confirmation_tc": 500, "stop_at_arrest": false},
      "duration_tc": 1000})");
  const auto& s = std::get<StressControlled>(c.protocol);
  EXPECT_EQ(s.pressure, 1e-5);
  EXPECT_EQ(s.stress_ratio, 0.35);
  EXPECT_EQ(s.cell_dof, CellDof::kAll);
  EXPECT_EQ(s.drive_stress, DriveStress::kContact);
  EXPECT_EQ(s.cell_mass, 0.207);
  EXPECT_EQ(c.outcome.arrest_inertial_number, 2e-6);
  EXPECT_EQ(c.outcome.confirmation_tc, 500);
  EXPECT_FALSE(c.outcome.stop_at_arrest);
  EXPECT_EQ(c.steps, 50000);  // 1000 t_c at 0.02 t_c a step
  const RunConfig again = parse(to_json(c).dump());
  EXPECT_EQ(to_json(again), to_json(c));
}

TEST(RunConfig, LammpsDriveStressRoundTrips) {
  const RunConfig c = parse(R"({"protocol": {"kind": "stress", "drive_stress": "contact+kinetic+rotational"}})");
  EXPECT_EQ(std::get<StressControlled>(c.protocol).drive_stress, DriveStress::kContactKineticAndRotational);
  EXPECT_EQ(to_json(c)["protocol"]["drive_stress"], "contact+kinetic+rotational");
  EXPECT_EQ(to_json(parse(to_json(c).dump())), to_json(c));
}

TEST(RunConfig, SampleIntervalBounds) {
  // A short run samples at its end by default, and its resolved config parses again.
  const RunConfig short_run = parse(R"({"steps": 30})");
  EXPECT_EQ(short_run.sample_every, 30);
  EXPECT_EQ(to_json(parse(to_json(short_run).dump())), to_json(short_run));
  EXPECT_EQ(parse(R"({"steps": 0})").sample_every, 1);
  EXPECT_EQ(parse(R"({"steps": 50, "sample_every": 50})").sample_every, 50);
  // Under stress control, four samples per smoothing window are the least accepted.
  EXPECT_NO_THROW(parse(R"({"protocol": {"kind": "stress"}, "sample_every": 625})"));
  const ConfigError e =
      parse_error(R"({"protocol": {"kind": "stress"}, "duration_tc": 1000, "sample_every": 626})");
  EXPECT_NE(std::string(e.what()).find("smoothing_tc"), std::string::npos) << e.what();
}

// A zero-length run is refused for its sample interval: the message names the field that
// made the run short as well.
TEST(RunConfig, AValueRefusedBecauseOfAnotherFieldNamesBoth) {
  const ConfigError by_duration = parse_error(R"({"duration_tc": 0, "sample_every": 500})");
  EXPECT_EQ(by_duration.field(), "sample_every");
  EXPECT_NE(std::string(by_duration.what()).find("duration_tc = 0"), std::string::npos) << by_duration.what();
  const ConfigError by_steps = parse_error(R"({"steps": 10, "sample_every": 500})");
  EXPECT_NE(std::string(by_steps.what()).find("steps = 10"), std::string::npos) << by_steps.what();
  const ConfigError by_pressure =
      parse_error(R"({"protocol": {"kind": "stress", "pressure": 0.5, "stress_ratio": 3}})");
  EXPECT_NE(std::string(by_pressure.what()).find("protocol.pressure"), std::string::npos) << by_pressure.what();
  const ConfigError by_min = parse_error(R"({"start": {"diameter_min": 1.2, "diameter_max": 1.0}})");
  EXPECT_NE(std::string(by_min.what()).find("start.diameter_min"), std::string::npos) << by_min.what();
}

// nlohmann refuses 1e999 with an out_of_range error, not a parse_error: still a ConfigError.
TEST(RunConfig, NumberOverflowIsMalformedJson) {
  const ConfigError e = parse_error(R"({"dt_tc": 1e999})");
  EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos) << e.what();
}

TEST(RunConfig, NumbersRejectANonFiniteSingleNumber) {
  const json doc = {{"x", std::numeric_limits<double>::infinity()}, {"y", {1, 2}}};
  JsonObjectReader r(doc, "f.json", "");
  EXPECT_THROW(r.numbers("x", {}), ConfigError);
  EXPECT_EQ(r.numbers("y", {}), (std::vector<double>{1, 2}));
  const json big = json::parse(R"({"n": [1, 9223372036854775808]})");
  JsonObjectReader ints(big, "f.json", "");
  EXPECT_THROW(ints.integers("n", {}), ConfigError);
}

TEST(RunConfig, UnknownFieldWithNewlineInItsNameIsOneLine) {
  const ConfigError e = parse_error(R"({"contact": {"mu\n_s": 0.3}})");
  EXPECT_EQ(e.field(), "contact.mu\n_s");
  EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
}

}  // namespace
}  // namespace flowarrest
