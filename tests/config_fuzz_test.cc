// Mutation fuzzing of every shipped config through the real program: each leaf replaced in
// turn by values of every kind, an unknown key at every object level, and broken text. Every
// case must either pass (`run --check`, `campaign launch --check`: the value is valid, the
// start is built and its first steps taken) or be refused with status 2 and one line that
// names the file and the field, never a signal, a hang or another status, and it must leave
// nothing behind. The cases are generated from the files, so a new config or field is fuzzed
// without a new test. By default a seeded sample of each file's cases runs; set
// FLOWARREST_FUZZ_LONG=1 to run all of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tests/cli_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

enum class ConfigKind { kRun, kCampaign };

struct ShippedConfig {
  fs::path path;
  ConfigKind kind;
};

void PrintTo(const ShippedConfig& c, std::ostream* os) { *os << c.path.string(); }

// Run and campaign configs under configs/ (reference-value files are not configs).
std::vector<ShippedConfig> shipped_configs() {
  std::vector<ShippedConfig> out;
  for (const auto& entry : fs::recursive_directory_iterator(testing::source_path("configs"))) {
    if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
    const json doc = json::parse(testing::read_text(entry.path()));
    if (doc.contains("values")) continue;
    out.push_back({entry.path(), doc.contains("sweep") || doc.contains("base") ? ConfigKind::kCampaign : ConfigKind::kRun});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
  return out;
}

// One fuzz case: the text to feed, and the field the one-line refusal must name ("" when
// the text is not a config at all, so that only the file can be named).
struct FuzzCase {
  std::string label;
  std::string text;
  std::string field;
};

// The dotted path error messages use: object keys, and an array's index only for an object in
// it (a number in a list is its list's).
std::string field_name(const json::json_pointer& pointer, const json& doc) {
  std::vector<std::string> tokens;
  for (json::json_pointer p = pointer; !p.empty(); p = p.parent_pointer()) tokens.push_back(p.back());
  std::reverse(tokens.begin(), tokens.end());
  std::string name;
  json::json_pointer at;
  for (const std::string& token : tokens) {
    const json& parent = doc.at(at);
    at /= token;
    if (parent.is_object()) name += (name.empty() ? "" : ".") + token;
    // An object in an array (a stage of protocol.stages) is named by its index.
    if (parent.is_array() && doc.at(at).is_object()) name += "[" + token + "]";
  }
  return name;
}

// The values every leaf is replaced with: each kind a field can wrongly hold, and the
// numbers at every edge of a range.
std::vector<std::pair<std::string, json>> replacements(const json& leaf) {
  const double magnitude = leaf.is_number() && leaf.get<double>() != 0 ? std::fabs(leaf.get<double>()) : 1.0;
  std::vector<std::pair<std::string, json>> out = {
      {"negative", leaf.is_number_integer() ? json(-static_cast<long>(std::max(1.0, magnitude))) : json(-magnitude)},
      {"zero", 0},
      {"tiny", 1e-12},
      {"huge", 1e300},
      {"string", "fuzz"},
      {"null", nullptr},
      {"true", true},
      {"empty_list", json::array()},
      {"list", json::array({1, 2})},
      {"empty_object", json::object()},
  };
  if (leaf.is_number_integer()) out.push_back({"huge_integer", 4611686018427387904LL});
  return out;
}

// Every case of one config file.
std::vector<FuzzCase> fuzz_cases(const json& doc, const std::string& text) {
  std::vector<FuzzCase> cases;
  const json flat = doc.flatten();  // every leaf, by its JSON pointer
  for (const auto& [pointer_text, leaf] : flat.items()) {
    const json::json_pointer pointer(pointer_text);
    for (const auto& [kind, value] : replacements(leaf)) {
      json mutated = doc;
      mutated[pointer] = value;
      cases.push_back({pointer_text + "=" + kind, mutated.dump(2), field_name(pointer, doc)});
    }
  }
  // An unknown key in every object, the top level included.
  std::vector<json::json_pointer> objects = {json::json_pointer()};
  for (const auto& [pointer_text, leaf] : flat.items()) {
    for (json::json_pointer p(pointer_text); !p.empty();) {
      p = p.parent_pointer();
      if (doc.at(p).is_object() && std::find(objects.begin(), objects.end(), p) == objects.end()) objects.push_back(p);
    }
  }
  for (const json::json_pointer& object : objects) {
    json mutated = doc;
    mutated[object]["fuzz_unknown_key"] = 1;
    const std::string field = field_name(object / "fuzz_unknown_key", mutated);
    cases.push_back({object.to_string() + "/fuzz_unknown_key", mutated.dump(2), field});
  }
  cases.push_back({"empty", "", ""});
  cases.push_back({"not_json", "this is not JSON\n", ""});
  for (int eighth = 1; eighth < 8; ++eighth) {
    cases.push_back({"truncated_" + std::to_string(eighth) + "/8", text.substr(0, text.size() * eighth / 8), ""});
  }
  return cases;
}

bool long_mode() {
  const char* v = std::getenv("FLOWARREST_FUZZ_LONG");
  return v && std::string(v) == "1";
}

// A seeded sample of the cases (all of them in long mode), the same on every run.
std::vector<FuzzCase> sampled(std::vector<FuzzCase> cases, const std::string& seed_text) {
  constexpr std::size_t kPerFile = 24;
  if (long_mode() || cases.size() <= kPerFile) return cases;
  std::mt19937_64 rng(std::hash<std::string>{}(seed_text));
  std::shuffle(cases.begin(), cases.end(), rng);
  cases.resize(kPerFile);
  return cases;
}

// A relative data-file path is anchored to its config's folder, which the fuzzed copy is not in.
json with_absolute_data_path(json doc, const fs::path& config) {
  for (const char* pointer : {"/start/path", "/base/start/path"}) {
    const json::json_pointer p(pointer);
    if (doc.contains(p) && doc[p].is_string()) doc[p] = fs::absolute(config.parent_path() / doc[p].get<std::string>()).string();
  }
  return doc;
}

std::set<std::string> entries_of(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

std::string test_name(const ::testing::TestParamInfo<ShippedConfig>& info) {
  std::string name = fs::relative(info.param.path, testing::source_path("configs")).replace_extension().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

class ConfigFuzz : public ::testing::TestWithParam<ShippedConfig> {
 protected:
  void SetUp() override { dir_ = testing::scratch_dir("config_fuzz_" + test_name({GetParam(), 0})); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string command_for(const fs::path& config) const {
    const std::string quoted = testing::shell_quote(config.string());
    const std::string binary = testing::shell_quote(FLOWARREST_BINARY);
    // A hang shows as status 124; every case runs in well under a minute.
    if (GetParam().kind == ConfigKind::kRun) return "timeout 120 " + binary + " run " + quoted + " --check";
    return "timeout 120 " + binary + " campaign launch " + quoted + " --db " +
           testing::shell_quote((dir_ / "fuzz.sqlite").string()) + " --check --quiet";
  }

  void expect_passed_or_refused(const FuzzCase& c) {
    const fs::path config = dir_ / "fuzz.json";
    testing::write_text(config, c.text);
    const std::set<std::string> before = entries_of(dir_);
    const testing::CliResult r = testing::run_shell(command_for(config), dir_);
    SCOPED_TRACE(c.label);
    std::set<std::string> after = entries_of(dir_);
    after.insert({"cli.stdout", "cli.stderr"});
    std::set<std::string> expected_after = before;
    expected_after.insert({"cli.stdout", "cli.stderr"});
    EXPECT_EQ(after, expected_after) << "the case left files behind";
    if (r.status == 0) {
      ++passed_;
      return;
    }
    ++refused_;
    EXPECT_EQ(r.status, 2) << "status " << r.status << " (-1: a signal; 124: a hang); stderr: " << r.err;
    testing::expect_usage_error(r, {config.string()});
    if (!c.field.empty()) {
      EXPECT_NE(r.err.find(c.field), std::string::npos) << "the error does not name '" << c.field << "': " << r.err;
    }
  }

  fs::path dir_;
  int passed_ = 0, refused_ = 0;
};

TEST_P(ConfigFuzz, EveryMutationPassesOrIsRefusedNamingItsField) {
  const std::string original = testing::read_text(GetParam().path);
  const json doc = with_absolute_data_path(json::parse(original), GetParam().path);
  const std::vector<FuzzCase> cases = sampled(fuzz_cases(doc, doc.dump(2)), GetParam().path.string());
  ASSERT_FALSE(cases.empty());
  for (const FuzzCase& c : cases) expect_passed_or_refused(c);
  // The original itself must pass: otherwise every case would be refused for its sake.
  const int passed_before = passed_;
  expect_passed_or_refused({"original", doc.dump(2), ""});
  EXPECT_EQ(passed_, passed_before + 1) << "the shipped config itself does not pass --check";
  EXPECT_GT(refused_, 0) << "no case was refused: the harness tests nothing";
  std::cout << GetParam().path.filename().string() << ": " << cases.size() << " cases, " << passed_ << " passed, "
            << refused_ << " refused\n";
}

INSTANTIATE_TEST_SUITE_P(Shipped, ConfigFuzz, ::testing::ValuesIn(shipped_configs()), test_name);

}  // namespace
}  // namespace flowarrest
