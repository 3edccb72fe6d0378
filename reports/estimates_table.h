#pragma once
// The three estimates of each boundary's critical values side by side: the bracket (the
// paper's definition: the midpoint between the arrested and the flowing state point that bracket the transition, half
// their gap as the error), the outcome model and the censored arrest-time model, each with its
// 95% interval (docs/critical-values.md). One row per boundary and quantity: x_c (the
// critical tau_a/p_a), mu_c, phi_c, Z_c and ac_c.
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"

namespace flowarrest::reports {

// The estimators, in column order, by their record method names.
extern const std::vector<std::string> kEstimators;  // bracket, outcome_model, arrest_time
// "bracket", "outcome_model" or "arrest_time"; throws std::invalid_argument otherwise.
std::string parse_estimator(const std::string& name);

struct Estimate {
  bool present = false;          // a record of this method and name exists
  std::optional<double> value;   // empty: the bound says why
  double error = 0;              // the 68% half-width (the bracket's error)
  std::optional<double> low95, high95;
  std::string bound;
};

struct EstimatesRow {
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  std::string quantity;             // x_c, mu_c, phi_c, Z_c, ac_c
  std::vector<Estimate> estimates;  // in kEstimators order
};

struct EstimatesTable {
  std::vector<EstimatesRow> rows;   // by boundary, then quantity
  std::vector<std::string> notes;   // the models' notes, one a boundary and method
};

EstimatesTable build_estimates_table(const std::vector<db::CriticalValueRecord>& records);
// An estimate as the tables show it ("0.3760 ± 0.0073", its bound, or "-"), and its 95%
// interval ("[0.3648, 0.3924]", or "" when it has none).
std::string estimate_text(const Estimate& e);
std::string interval_text(const Estimate& e);
std::string render_estimates_markdown(const EstimatesTable& table);
// Columns mu_s,p_a,N,quantity, then per estimator E: E,E_err,E_low95,E_high95,E_bound.
std::string render_estimates_csv(const EstimatesTable& table);

}  // namespace flowarrest::reports
