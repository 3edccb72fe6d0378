#pragma once
// What a campaign left in its database that must not depend on how it ran (killed, resumed,
// stopped by a full disk): its runs, their results and time series but for the wall-clock
// figures, and its critical values. Two campaigns that did the same work hold the same record,
// bit for bit (REAL values come back as the shortest text that reads back as the same double).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "db/store.h"

namespace flowarrest::testing {

struct CampaignRecord {
  db::Store::Table runs, results, timeseries, critical;
};

// A summary without what measures the machine rather than the run.
inline std::string without_machine_figures(const std::string& summary_json) {
  nlohmann::json j = nlohmann::json::parse(summary_json);
  for (const char* key : {"wall_seconds", "particle_steps_per_second", "memory_bytes_per_particle"}) j.erase(key);
  return j.dump();
}

inline CampaignRecord campaign_record(const std::filesystem::path& db) {
  const db::Store store = db::Store::open(db.string(), db::Store::Mode::kReadOnly);
  CampaignRecord r;
  r.runs = store.query("SELECT hash, spec_json, mu_s, stress_ratio, pressure, n, seed, status FROM runs ORDER BY hash");
  r.results = store.query("SELECT r.hash, res.* FROM results res JOIN runs r ON r.id = res.run_id ORDER BY r.hash");
  const auto& columns = r.results.columns;
  const auto column = [&](const std::string& name) {
    const auto at = std::find(columns.begin(), columns.end(), name);
    if (at == columns.end()) throw std::out_of_range("results has no column " + name);
    return static_cast<std::size_t>(at - columns.begin());
  };
  for (auto& row : r.results.rows) {
    row.at(column("run_id")).clear();  // ids follow the order in which runs were planned
    row.at(column("wall_seconds")).clear();
    row.at(column("summary_json")) = without_machine_figures(row.at(column("summary_json")));
  }
  r.timeseries = store.query(
      "SELECT r.hash, t.time_tc, t.phi, t.mu, t.p, t.gdot, t.I, t.Z FROM timeseries t JOIN runs r ON r.id = t.run_id "
      "ORDER BY r.hash, t.time_tc");
  r.critical = store.query(
      "SELECT mu_s, pressure, n, name, value, error, bound, note FROM critical_values ORDER BY mu_s, pressure, n, name");
  return r;
}

inline void expect_same_record(const CampaignRecord& got, const CampaignRecord& expected) {
  EXPECT_EQ(got.runs.rows, expected.runs.rows) << "the same runs, each once, all done";
  EXPECT_EQ(got.results.columns, expected.results.columns);
  ASSERT_EQ(got.results.rows.size(), expected.results.rows.size()) << "one result a run";
  for (std::size_t k = 0; k < got.results.rows.size(); ++k) {
    EXPECT_EQ(got.results.rows[k], expected.results.rows[k]) << "the result of run " << expected.results.rows[k].at(0);
  }
  EXPECT_EQ(got.timeseries.rows, expected.timeseries.rows) << "the time series";
  EXPECT_EQ(got.critical.rows, expected.critical.rows) << "the critical values";
}

}  // namespace flowarrest::testing
