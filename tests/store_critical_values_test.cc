// Critical values of several methods side by side, with confidence intervals and settings
// (schema version 5), and a version 4 file migrated with its values kept as the bracket's.
#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "db/internal/schema.h"
#include "db/store.h"
#include "tests/test_support.h"

namespace flowarrest::db {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string scratch_file(const std::string& test) {
  return (flowarrest::testing::scratch_dir("store_critical_" + test) / "results.sqlite").string();
}

std::vector<std::vector<std::string>> rows_of(const std::string& path, const std::string& sql) {
  return Store::open(path, Store::Mode::kReadOnly).query(sql).rows;
}

void expect_same_record(const CriticalValueRecord& got, const CriticalValueRecord& expected) {
  EXPECT_EQ(got.mu_s, expected.mu_s);
  EXPECT_EQ(got.pressure, expected.pressure);
  EXPECT_EQ(got.n, expected.n);
  EXPECT_EQ(got.name, expected.name);
  EXPECT_EQ(got.value, expected.value) << expected.method << " " << expected.name;
  EXPECT_EQ(got.error, expected.error);
  EXPECT_EQ(got.bound, expected.bound);
  EXPECT_EQ(got.note, expected.note);
  EXPECT_EQ(got.method, expected.method);
  EXPECT_EQ(got.low68, expected.low68) << expected.method << " " << expected.name;
  EXPECT_EQ(got.high68, expected.high68) << expected.method << " " << expected.name;
  EXPECT_EQ(got.low95, expected.low95) << expected.method << " " << expected.name;
  EXPECT_EQ(got.high95, expected.high95) << expected.method << " " << expected.name;
  EXPECT_EQ(got.settings, expected.settings);
}

CriticalValueRecord bracket_mu_c() { return {0.3, 1e-4, 1000, "mu_c", 0.41, 0.02, "", "bracket 0.4..0.42"}; }

CriticalValueRecord outcome_model_mu_c() {
  CriticalValueRecord v{0.3, 1e-4, 1000, "mu_c", 0.389, 0.008, "", "probit over 60 runs"};
  v.method = "outcome_model";
  v.low68 = 0.381;
  v.high68 = 0.397;
  v.low95 = 0.371;
  v.high95 = 0.402;
  v.settings = R"({"penalty":"firth"})";
  return v;
}

// An interval the data bound on one side only.
CriticalValueRecord arrest_time_mu_c() {
  CriticalValueRecord v{0.3, 1e-4, 1000, "mu_c", 0.395, 0.0, "", "censored arrest times"};
  v.method = "arrest_time";
  v.low68 = 0.390;
  v.high68 = kInf;
  v.low95 = -kInf;
  v.high95 = kInf;
  return v;
}

TEST(StoreCriticalValues, EveryMethodsValuesRoundTripWithTheirIntervalsAndSettings) {
  const std::string path = scratch_file("methods");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  const std::vector<CriticalValueRecord> written = {bracket_mu_c(), outcome_model_mu_c(), arrest_time_mu_c()};
  store.replace_critical_values(campaign, written);

  const auto read = store.critical_values(campaign);
  ASSERT_EQ(read.size(), written.size()) << "the same name under three methods is three values";
  for (std::size_t k = 0; k < read.size(); ++k) expect_same_record(read[k], written[k]);
  EXPECT_TRUE(std::isinf(*read[2].high68) && *read[2].high68 > 0);
  EXPECT_TRUE(std::isinf(*read[2].low95) && *read[2].low95 < 0);
  EXPECT_EQ(read[0].method, "bracket") << "the default method";
  EXPECT_EQ(rows_of(path, "SELECT typeof(high68), typeof(low95) FROM critical_values WHERE method = 'arrest_time'"),
            (std::vector<std::vector<std::string>>{{"real", "real"}}))
      << "infinite ends are stored as REAL, not NULL";
}

TEST(StoreCriticalValues, TheCriticalViewShowsTheMethodAndThe95PercentInterval) {
  const std::string path = scratch_file("view");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  CriticalValueRecord unbracketed{0.3, 1e-4, 1000, "phi_c", std::nullopt, 0, "> 0.45", "no flow side"};
  store.replace_critical_values(campaign, {bracket_mu_c(), outcome_model_mu_c(), arrest_time_mu_c(), unbracketed});
  EXPECT_EQ(rows_of(path, "SELECT method, name, shown, low95, high95 FROM critical WHERE campaign = 'sweep' ORDER BY method, name"),
            (std::vector<std::vector<std::string>>{{"arrest_time", "mu_c", "0.395 [-Inf, Inf]", "-inf", "inf"},
                                                   {"bracket", "mu_c", "0.41 +- 0.02", "", ""},
                                                   {"bracket", "phi_c", "unbracketed > 0.45", "", ""},
                                                   {"outcome_model", "mu_c", "0.389 [0.371, 0.402]", "0.371", "0.402"}}));
}

TEST(StoreCriticalValues, AMethodNamesEachValueOnce) {
  const std::string path = scratch_file("unique");
  Store store = Store::open(path);
  const auto campaign = store.create_or_get_campaign("sweep", "{}");
  store.replace_critical_values(campaign, {bracket_mu_c()});
  EXPECT_THROW(store.replace_critical_values(campaign, {outcome_model_mu_c(), outcome_model_mu_c()}), StoreError);
  const auto kept = store.critical_values(campaign);
  ASSERT_EQ(kept.size(), 1u) << "a replacement that fails changes nothing";
  expect_same_record(kept[0], bracket_mu_c());
}

// A file of version 4, made by version 4's own migrations, with rows as that version wrote them.
void write_version_4_file(const std::string& path) {
  SQLite::Database raw(path, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
  internal::migrate_schema(raw, 0, 4);
  raw.exec(R"sql(
    INSERT INTO campaigns (id, name, config_json) VALUES (1, 'sweep', '{}');
    INSERT INTO runs (id, hash, spec_json, mu_s, stress_ratio, pressure, n, seed, status)
      VALUES (1, 'a', '{}', 0.3, 0.2, 1e-4, 1000, 1, 'done'), (2, 'b', '{}', 0.3, 0.6, 1e-4, 1000, 1, 'done'),
             (3, 'c', '{}', 0.3, 0.6, 1e-4, 1000, 2, 'queued');
    INSERT INTO campaign_runs (campaign_id, run_id) VALUES (1, 1), (1, 2), (1, 3);
    INSERT INTO results (run_id, outcome, t_arrest_tc, strain, steps, wall_seconds, summary_json)
      VALUES (1, 'arrest', 120.5, 0.1, 5000, 1.0, '{"collision_time": 0.5, "dt": 0.02}'),
             (2, 'flow', NULL, 3.0, 10000, 2.0, '{"collision_time": 0.5, "dt": 0.02}');
    INSERT INTO critical_values (campaign_id, mu_s, pressure, n, name, value, error, bound, note)
      VALUES (1, 0.3, 1e-4, 1000, 'mu_c', 0.41, 0.02, '', 'bracket 0.4..0.42'),
             (1, 0.3, 1e-4, 1000, 'phi_c', NULL, 0, '> 0.45', 'no flow side');
  )sql");
}

TEST(StoreMigration, AVersion4FileKeepsItsCriticalValuesAsTheBracketsAndGetsItsRunDurations) {
  const std::string path = scratch_file("version4");
  write_version_4_file(path);
  EXPECT_THROW(Store::open(path, Store::Mode::kReadOnly), StoreError) << "read-only never migrates";

  Store store = Store::open(path);
  EXPECT_EQ(rows_of(path, "SELECT group_concat(version) FROM schema_migrations"),
            (std::vector<std::vector<std::string>>{{"1,2,3,4,5,6,7,8"}}));
  CriticalValueRecord phi_c{0.3, 1e-4, 1000, "phi_c", std::nullopt, 0, "> 0.45", "no flow side"};
  const auto read = store.critical_values(1);
  ASSERT_EQ(read.size(), 2u);
  expect_same_record(read[0], bracket_mu_c());
  expect_same_record(read[1], phi_c);
  EXPECT_EQ(rows_of(path, "SELECT method, shown FROM critical ORDER BY name"),
            (std::vector<std::vector<std::string>>{{"bracket", "0.41 +- 0.02"}, {"bracket", "unbracketed > 0.45"}}));

  const auto runs = store.done_runs(1);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_DOUBLE_EQ(runs[0].duration_tc, 5000 * 0.02 / 0.5) << "filled by the migration from the summaries";
  EXPECT_DOUBLE_EQ(runs[1].duration_tc, 10000 * 0.02 / 0.5);
  EXPECT_EQ(store.counts(1).queued, 1);
  EXPECT_EQ(store.counts(1).done, 2);
  EXPECT_TRUE(store.integrity_ok());
}

}  // namespace
}  // namespace flowarrest::db
