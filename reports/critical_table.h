#pragma once
// The critical-value table of a campaign: one row per flow-arrest boundary (mu_s, p_a, N),
// built from the store's critical-value records and rendered as Markdown, CSV or LaTeX.
// An unbracketed value is never shown as a number: it shows its bound ("> 0.45") when the bound
// is an inequality, else "unbracketed" (or "not fitted" for the arrest-time fit).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"

namespace flowarrest::reports {

// A column holding a value with its error: the record name, and its headings.
struct CriticalQuantity {
  const char* record;  // e.g. "mu_c"; also the CSV column name
  const char* label;   // plain-text heading (Markdown, campaign commands)
  const char* latex;   // LaTeX heading
};
// mu_c, phi_c, Z_c, ac_c, phi_J, Z_J, mu_c_fit, bracket_width, in column order.
extern const std::vector<CriticalQuantity> kCriticalQuantities;

// One quantity of one boundary.
struct CriticalCell {
  bool present = false;          // the boundary has a record of this name
  std::optional<double> value;   // empty when unbracketed (or not present)
  double error = 0;
  std::string bound;             // the record's bound when the value is empty
};

struct CriticalRow {
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  std::vector<CriticalCell> cells;                  // in kCriticalQuantities order
  std::optional<std::int64_t> state_points, runs;
  std::optional<double> bracket_low, bracket_high;  // applied tau_a/p_a of the bracketing points
};

struct CriticalTable {
  std::vector<CriticalRow> rows;  // sorted by (mu_s, p_a, N)
};

// The table of one estimator's records (bracket, outcome_model or arrest_time; see
// docs/critical-values.md), with the bracket's records for the quantities it does not estimate
// (phi_J, Z_J, the counts and the bracket itself).
CriticalTable build_critical_table(const std::vector<db::CriticalValueRecord>& records,
                                   const std::string& method = "bracket");

// The row of boundary (mu_s, p_a, N), or nullptr.
const CriticalRow* find_row(const CriticalTable& table, double mu_s, double pressure, std::int64_t n);
// The row's cell of a kCriticalQuantities record name; throws std::invalid_argument for another name.
const CriticalCell& cell(const CriticalRow& row, const std::string& record);

// "0.340 ± 0.012": the value rounded to the error's second significant digit.
std::string with_error(double value, double error);

// "0.340 ± 0.012" (the value rounded to the error's second significant digit); for an absent
// value its bound when that is an inequality ("> 0.45") or "not fitted", else "unbracketed";
// "-" when there is no record.
std::string display(const CriticalCell& cell);

// The table as display strings, headings and rows; the one formatting of the cells, shared by
// the Markdown renderer and the campaign commands' aligned text table.
struct DisplayTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};
DisplayTable display_table(const CriticalTable& table);

std::string render_markdown(const CriticalTable& table);
// Several campaigns' tables as one, each row led by its campaign's name: a sensitivity study
// (the same boundaries with one parameter changed) then reads down a column.
struct LabelledTable {
  std::string label;
  CriticalTable table;
};
std::string render_markdown(const std::vector<LabelledTable>& tables);
// A leading campaign column before render_csv's columns.
std::string render_csv(const std::vector<LabelledTable>& tables);

// Columns mu_s,p_a,N, then per quantity Q: Q,Q_err,Q_bound (value and error at full
// precision; an unbracketed value leaves Q and Q_err empty and fills Q_bound), then
// state_points,runs,bracket_low,bracket_high.
std::string render_csv(const CriticalTable& table);
// A complete tabular environment (booktabs-free), values as "0.340 $\pm$ 0.012".
std::string render_latex(const CriticalTable& table);

enum class ReportFormat { kMarkdown, kCsv, kLatex };
// "md", "csv" or "tex"; throws std::invalid_argument otherwise.
ReportFormat parse_report_format(const std::string& name);
std::string render(const CriticalTable& table, ReportFormat format);

}  // namespace flowarrest::reports
