#pragma once
// Hysteresis as a critical value: mu_stop, where a flow started from a dilute gas stops (a
// campaign's mu_c), beside mu_start, where an arrested packing loaded from rest starts to flow
// (the mu_c of a campaign of protocol paths whose parents arrested; docs/protocol-paths.md),
// boundary by boundary, with their difference mu_start - mu_stop and its interval.
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "reports/estimates_table.h"
#include "reports/gnuplot.h"

namespace flowarrest::reports {

struct HysteresisRow {
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  Estimate stop, start;  // the chosen estimator's mu_c of each campaign
  // Both measured: the difference, its 68% half-width (the two half-widths in quadrature) and
  // its 95% interval (1.96 of that), as for two independent, roughly normal estimates.
  std::optional<double> difference, error, low95, high95;
};

struct HysteresisTable {
  std::string estimate;            // bracket | outcome_model | arrest_time
  std::vector<HysteresisRow> rows;  // the boundaries both campaigns have, by (mu_s, p_a, N)
};

// Throws std::invalid_argument (one line) for an unknown estimator, or when the campaigns share
// no boundary.
HysteresisTable build_hysteresis_table(const std::vector<db::CriticalValueRecord>& stop,
                                       const std::vector<db::CriticalValueRecord>& start, const std::string& estimate);
std::string render_hysteresis_markdown(const HysteresisTable& table);
// Columns mu_s,p_a,N, then mu_stop, mu_start and difference, each value,error,low95,high95.
std::string render_hysteresis_csv(const HysteresisTable& table);
// mu_stop and mu_start against mu_s with their 95% intervals, a series a (p_a, N).
Plot hysteresis_plot(const HysteresisTable& table);

}  // namespace flowarrest::reports
