#pragma once
// The finite-size table: one critical value (mu_c, phi_c, ...) of one friction coefficient at
// every system size the given campaigns measured, each with its interval, and its limit as N
// grows, y(N) = y_inf + a N^-g (analysis/finite_size.h; docs/critical-values.md, section 8).
#include <optional>
#include <string>
#include <vector>

#include "analysis/finite_size.h"
#include "db/records.h"
#include "reports/gnuplot.h"

namespace flowarrest::reports {

// One campaign's critical-value records, by its name.
struct SizeSource {
  std::string campaign;
  std::vector<db::CriticalValueRecord> records;
};

struct FiniteSizeRequest {
  double mu_s = 0;
  std::optional<double> pressure;             // empty: the campaigns must share one p_a
  std::string estimate = "outcome_model";     // bracket | outcome_model | arrest_time
  std::vector<std::string> quantities = {"mu_c", "phi_c"};
  analysis::FiniteSizeSettings settings;
};

struct SizeValue {
  std::string campaign;
  std::int64_t n = 0;
  double pressure = 0;
  double value = 0, error = 0;            // error: the estimate's 68% half-width
  std::optional<double> low95, high95;
};

struct FiniteSizeRow {
  std::string quantity;
  std::vector<SizeValue> points;  // by N, then campaign
  analysis::FiniteSizeEstimate fit;
  std::vector<std::string> notes;  // sizes left out and why
};

struct FiniteSizeTable {
  FiniteSizeRequest request;
  std::vector<FiniteSizeRow> rows;  // in the request's quantity order
};

// Throws std::invalid_argument (one line) when no campaign has a boundary at mu_s (and p_a),
// when the boundaries found lie at several p_a and none was asked for, or for an unknown
// estimator.
FiniteSizeTable build_finite_size_table(const std::vector<SizeSource>& sources, const FiniteSizeRequest& request);
std::string render_finite_size_markdown(const FiniteSizeTable& table);
// Columns quantity,campaign,N,p_a,value,error,low95,high95, then one row per quantity with
// campaign "limit" and N "inf": y_inf, its 68% half-width (mean of the two sides), and its 95% ends.
std::string render_finite_size_csv(const FiniteSizeTable& table);

// The figure of one row: the values against N^-g (g the fit's exponent, so that the model is a
// line), with their 95% intervals, the fitted line and y_inf at N^-g = 0 with its 95% interval.
// Empty when the row has no fit.
std::optional<Plot> finite_size_plot(const FiniteSizeTable& table, const FiniteSizeRow& row);

}  // namespace flowarrest::reports
