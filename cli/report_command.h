#pragma once
// `flowarrest report critical|figures|all`: the critical-value table, the figures, and the whole
// report bundle of a campaign (reports/), from the database opened read-only.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace flowarrest::cli {

struct ReportCommandOptions {
  std::string db_path;
  std::string campaign;  // may be omitted when the database holds one campaign
  std::vector<std::string> campaigns;  // report critical: one or more (--campaign repeated)
  std::string format = "md";
  std::string out;       // empty: stdout
  std::string figures_out;  // report figures and report all: the directory
  std::string reference;    // report compare and report all: published values (reference_values.h)
  std::string estimate = "bracket";  // report critical and compare: bracket | outcome_model | arrest_time
  std::string critical_from;  // report compare and report all: the campaign alpha and beta take mu_c, phi_c from
  // report finite-size:
  double mu_s = 0;
  double pressure = 0;  // 0: the boundaries' only p_a
  std::vector<std::string> quantities = {"mu_c", "phi_c"};
  std::string size_estimate = "outcome_model";
  double exponent = 0;  // 0: fitted
  double min_exponent = 0.1, max_exponent = 3.0;
  std::string size_figures;  // a directory for finite_size_<quantity>.png|svg; empty: none
  // report hysteresis: the dilute-start campaign (mu_stop) and the loaded-from-rest one (mu_start)
  std::string stop_campaign, start_campaign;
  std::string hysteresis_estimate = "outcome_model";
  // report paths: LABEL=CAMPAIGN, the first the reference; campaigns of reversals; pairs of
  // mu_stop and mu_start campaigns, in order
  std::vector<std::string> paths, reversals, stops, starts;
};

void add_report_commands(CLI::App& app, ReportCommandOptions& options);
// Exit status: 0 done, 2 bad input (missing database, unknown campaign, bad format, no
// critical values yet, unwritable --out).
int report_critical(const ReportCommandOptions& o);
// Writes the figures into --out and prints each file written and each figure skipped.
// Exit status: 0 done, 2 bad input (missing database, unknown campaign, nothing to plot,
// unwritable --out), 1 when gnuplot is missing or fails.
int report_figures(const ReportCommandOptions& o);
// The campaign's values against published ones (reports/reference_comparison.h), with a
// verdict each. Exit status as report_critical; a bad reference file is bad input (2).
int report_compare(const ReportCommandOptions& o);
// Writes the bundle (reports/bundle.h) into --out and prints where it is and what was skipped.
// Exit status as report_figures.
int report_all(const ReportCommandOptions& o);
// One critical value at every N the campaigns measured at --mu-s, and its limit as N grows
// (reports/finite_size_table.h). Exit status as report_critical.
int report_finite_size(const ReportCommandOptions& o);
// mu_stop of one campaign beside mu_start of a campaign of protocol paths, and their
// difference (reports/hysteresis_table.h). Exit status as report_critical.
int report_hysteresis(const ReportCommandOptions& o);
// The protocol paths' report into --out (docs/protocol-paths.md): a^c/Z against mu per path
// (fabric_paths.md|csv|png|svg), each reversal campaign's transient (transient_NAME.*), and
// for each --stop and --start pair the hysteresis table and figure (hysteresis_START.*). Exit
// status as report_figures.
int report_paths(const ReportCommandOptions& o);

}  // namespace flowarrest::cli
