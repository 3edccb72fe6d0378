#include "cli/report_command.h"
#include "cli/help_text.h"

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

#include "cli/campaign_command.h"
#include "cli/input_errors.h"
#include "campaign/text_file.h"
#include "db/store.h"
#include "reports/bundle.h"
#include "reports/critical_table.h"
#include "reports/estimates_table.h"
#include "reports/figures.h"
#include "reports/finite_size_table.h"
#include "reports/hysteresis_table.h"
#include "reports/path_fabric.h"
#include "reports/path_transient.h"
#include "reports/flow_scaling.h"
#include "reports/reference_comparison.h"
#include "reports/gnuplot.h"

namespace flowarrest::cli {

namespace {

// Opens the database read-only and runs report(store), mapping the reports' errors to exit
// statuses: nothing to report or an unwritable output is bad input (2), a missing or failing
// gnuplot is a failure (1).
template <class Report>
int with_store(const ReportCommandOptions& o, const Report& report) {
  return exit_status_of([&] {
    if (!std::filesystem::exists(o.db_path)) throw db::StoreError(fmt::format("{}: no such database", o.db_path));
    const db::Store store = db::Store::open(o.db_path, db::Store::Mode::kReadOnly);
    try {
      return report(store);
    } catch (const reports::ReportDataError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    } catch (const reports::GnuplotError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    } catch (const std::filesystem::filesystem_error& e) {
      std::cerr << fmt::format("error: {}: cannot write the report ({})\n", e.path1().empty() ? o.figures_out : e.path1().string(), e.code().message());
      return 2;
    }
  });
}

// with_store for the campaign --campaign names (or the database's only one).
template <class Report>
int with_campaign(const ReportCommandOptions& o, const Report& report) {
  return with_store(o, [&](const db::Store& store) { return report(store, resolve_campaign(store, o.db_path, o.campaign)); });
}

void write_or_print(const ReportCommandOptions& o, const std::string& text) {
  if (o.out.empty()) {
    std::cout << text;
  } else {
    write_atomically(o.out, text);
  }
}

std::vector<db::CriticalValueRecord> critical_records_of(const db::Store& store, std::int64_t id,
                                                        const std::string& name) {
  auto records = store.critical_values(id);
  if (records.empty()) {
    throw reports::ReportDataError((name.empty() ? "" : "campaign '" + name + "': ") +
                                   "no critical values yet: run or resume the campaign");
  }
  return records;
}

// The table of one estimator (--estimate), the bracket's by default.
reports::CriticalTable critical_table_of(const db::Store& store, std::int64_t id, const std::string& name,
                                         const std::string& estimate) {
  return reports::build_critical_table(critical_records_of(store, id, name), estimate);
}

// Several campaigns in one table, a campaign column first (md or csv).
int report_critical_of_campaigns(const ReportCommandOptions& o) {
  if (o.format != "md" && o.format != "csv") {
    throw std::invalid_argument("--format: several campaigns are tabled as md or csv (got \"" + o.format + "\")");
  }
  return with_store(o, [&](const db::Store& store) {
    std::vector<reports::LabelledTable> tables;
    std::string estimates;  // Markdown only, as for one campaign: each campaign's three estimators
    for (const auto& name : o.campaigns) {
      const auto records = critical_records_of(store, resolve_campaign(store, o.db_path, name), name);
      tables.push_back({name, reports::build_critical_table(records, o.estimate)});
      estimates += "\nCampaign " + name + ", the three estimators:\n\n" +
                   reports::render_estimates_markdown(reports::build_estimates_table(records));
    }
    write_or_print(o, o.format == "csv" ? reports::render_csv(tables) : reports::render_markdown(tables) + estimates);
    return 0;
  });
}

// --critical-from: that campaign's critical table, held here for the fits that point into it.
struct FitCriticalSource {
  std::optional<reports::CriticalTable> table;
  std::string name;
  reports::FitCritical fit() const { return table ? reports::FitCritical{&*table, name} : reports::FitCritical{}; }
};

FitCriticalSource fit_critical_source(const db::Store& store, const ReportCommandOptions& o) {
  FitCriticalSource source;
  if (o.critical_from.empty()) return source;
  const std::int64_t id = resolve_campaign(store, o.db_path, o.critical_from);
  source.table = critical_table_of(store, id, o.critical_from, o.estimate);
  source.name = o.critical_from;
  return source;
}

void print_figure_notes(const reports::FiguresSummary& summary) {
  for (const auto& s : summary.skipped) std::cout << "skipped " << s.name << ": " << s.reason << "\n";
  for (const auto& note : summary.notes) std::cout << "note: " << note << "\n";
}

}  // namespace

int report_critical(const ReportCommandOptions& o) {
  return exit_status_of([&] {
    if (o.campaigns.size() > 1) return report_critical_of_campaigns(o);
    // The format is checked before the database is touched.
    const reports::ReportFormat format = reports::parse_report_format(o.format);
    ReportCommandOptions one = o;
    one.campaign = o.campaigns.empty() ? "" : o.campaigns.front();
    return with_campaign(one, [&](const db::Store& store, std::int64_t id) {
      const auto records = critical_records_of(store, id, "");
      std::string text = reports::render(reports::build_critical_table(records, o.estimate), format);
      // Markdown is read by people: the three estimators side by side follow the main table.
      if (format == reports::ReportFormat::kMarkdown) {
        text += "\n" + reports::render_estimates_markdown(reports::build_estimates_table(records));
      }
      write_or_print(o, text);
      return 0;
    });
  });
}

int report_compare(const ReportCommandOptions& o) {
  return exit_status_of([&] {
    // The format and the reference are checked before the database is touched.
    if (o.format != "md" && o.format != "csv") throw std::invalid_argument("--format: must be md or csv (got \"" + o.format + "\")");
    const reports::ReferenceSet reference = reports::read_reference_values(o.reference);
    return with_campaign(o, [&](const db::Store& store, std::int64_t id) {
      const reports::CriticalTable critical = critical_table_of(store, id, "", o.estimate);
      const FitCriticalSource from = fit_critical_source(store, o);
      const auto scalings = reports::flow_scalings(reports::measured_points(store.state_points(id)), critical, from.fit());
      const auto rows = reports::compare_with_reference(reference, critical, scalings);
      write_or_print(o, o.format == "csv" ? reports::render_comparison_csv(rows)
                                          : reports::render_comparison_markdown(reference, rows));
      return 0;
    });
  });
}

int report_figures(const ReportCommandOptions& o) {
  return with_campaign(o, [&](const db::Store& store, std::int64_t id) {
    const reports::FiguresSummary summary = reports::write_figures(store, id, o.figures_out);
    for (const auto& path : summary.written) std::cout << path.string() << "\n";
    print_figure_notes(summary);
    return 0;
  });
}

int report_all(const ReportCommandOptions& o) {
  return exit_status_of([&] {
    std::optional<reports::ReferenceSet> reference;
    if (!o.reference.empty()) reference = reports::read_reference_values(o.reference);
    return with_campaign(o, [&](const db::Store& store, std::int64_t id) {
      const FitCriticalSource from = fit_critical_source(store, o);
      const reports::BundleSummary summary =
          reports::write_bundle(store, id, o.db_path, o.figures_out, reference ? &*reference : nullptr, from.fit());
    std::cout << fmt::format("{}: {} files; open {}\n", o.figures_out, summary.files.size(),
                             (std::filesystem::path(o.figures_out) / "README.md").string());
      print_figure_notes(summary.figures);
      return 0;
    });
  });
}

namespace {

// finite_size_<quantity>.png|svg into dir for each row with a fit; the paths written, or why
// not, on standard error (standard output may hold the table).
void write_finite_size_figures(const reports::FiniteSizeTable& table, const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (const auto& row : table.rows) {
    const auto plot = reports::finite_size_plot(table, row);
    if (!plot) {
      std::cerr << "skipped finite_size_" << row.quantity << ": no fit\n";
      continue;
    }
    for (const auto& path : reports::render(*plot, dir, "finite_size_" + row.quantity)) std::cerr << path.string() << "\n";
  }
}

}  // namespace

int report_finite_size(const ReportCommandOptions& o) {
  return exit_status_of([&] {
    if (o.format != "md" && o.format != "csv") throw std::invalid_argument("--format: must be md or csv (got \"" + o.format + "\")");
    reports::FiniteSizeRequest request;
    request.mu_s = o.mu_s;
    if (o.pressure > 0) request.pressure = o.pressure;
    request.estimate = o.size_estimate;
    request.quantities = o.quantities;
    if (o.exponent > 0) request.settings.exponent = o.exponent;
    request.settings.min_exponent = o.min_exponent, request.settings.max_exponent = o.max_exponent;
    if (!request.settings.exponent && !(o.max_exponent > o.min_exponent)) {
      throw std::invalid_argument(fmt::format("--max-exponent {:g} is not above --min-exponent {:g}", o.max_exponent, o.min_exponent));
    }
    return with_store(o, [&](const db::Store& store) {
      std::vector<reports::SizeSource> sources;
      for (const auto& name : o.campaigns) {
        sources.push_back({name, critical_records_of(store, resolve_campaign(store, o.db_path, name), name)});
      }
      if (sources.empty()) {
        const std::int64_t id = resolve_campaign(store, o.db_path, "");  // throws unless there is one
        sources.push_back({store.campaign_names().front(), critical_records_of(store, id, "")});
      }
      const reports::FiniteSizeTable table = reports::build_finite_size_table(sources, request);
      write_or_print(o, o.format == "csv" ? reports::render_finite_size_csv(table)
                                          : reports::render_finite_size_markdown(table));
      if (!o.size_figures.empty()) write_finite_size_figures(table, o.size_figures);
      return 0;
    });
  });
}

int report_hysteresis(const ReportCommandOptions& o) {
  return exit_status_of([&] {
    if (o.format != "md" && o.format != "csv") throw std::invalid_argument("--format: must be md or csv (got \"" + o.format + "\")");
    return with_store(o, [&](const db::Store& store) {
      const auto stop = critical_records_of(store, resolve_campaign(store, o.db_path, o.stop_campaign), o.stop_campaign);
      const auto start =
          critical_records_of(store, resolve_campaign(store, o.db_path, o.start_campaign), o.start_campaign);
      const auto table = reports::build_hysteresis_table(stop, start, o.hysteresis_estimate);
      write_or_print(o, o.format == "csv" ? reports::render_hysteresis_csv(table)
                                          : reports::render_hysteresis_markdown(table));
      return 0;
    });
  });
}

namespace {

// LABEL=CAMPAIGN, or CAMPAIGN (labelled by its name).
reports::PathCampaign path_campaign(const db::Store& store, const std::string& db_path, const std::string& spec) {
  const auto eq = spec.find('=');
  const std::string label = eq == std::string::npos ? spec : spec.substr(0, eq);
  const std::string name = eq == std::string::npos ? spec : spec.substr(eq + 1);
  if (label.empty() || name.empty()) throw std::invalid_argument("--path: '" + spec + "' is not LABEL=CAMPAIGN");
  return {label, resolve_campaign(store, db_path, name)};
}

// NAME.md, NAME.csv and the figure NAME.png|svg into dir; prints each file.
void write_table_and_figure(const std::filesystem::path& dir, const std::string& name, const std::string& markdown,
                            const std::string& csv, const reports::Plot& plot) {
  write_atomically((dir / (name + ".md")).string(), markdown);
  write_atomically((dir / (name + ".csv")).string(), csv);
  std::cerr << (dir / (name + ".md")).string() << "\n" << (dir / (name + ".csv")).string() << "\n";
  for (const auto& path : reports::render(plot, dir, name)) std::cerr << path.string() << "\n";
}

}  // namespace

int report_paths(const ReportCommandOptions& o) {
  return exit_status_of([&] {
    if (o.paths.empty() && o.reversals.empty() && o.stops.empty() && o.starts.empty()) {
      throw std::invalid_argument("--path, --reversal or --stop and --start: nothing to report");
    }
    if (o.stops.size() != o.starts.size()) {
      throw std::invalid_argument(fmt::format("--stop and --start go together: {} --stop for {} --start", o.stops.size(), o.starts.size()));
    }
    return with_store(o, [&](const db::Store& store) {
      const std::filesystem::path dir = o.figures_out;
      std::filesystem::create_directories(dir);
      if (!o.paths.empty()) {
        std::vector<reports::PathCampaign> paths;
        std::vector<std::string> labels;
        for (const auto& spec : o.paths) {
          paths.push_back(path_campaign(store, o.db_path, spec));
          labels.push_back(paths.back().label);
        }
        const auto states = reports::read_path_states(store, paths);
        const auto table = reports::build_path_fabric_table(states, labels);
        write_table_and_figure(dir, "fabric_paths", reports::render_path_fabric_markdown(table),
                               reports::render_path_fabric_csv(table), reports::path_fabric_plot(states, table));
      }
      for (const auto& name : o.reversals) {
        const auto runs = reports::read_transients(store, resolve_campaign(store, o.db_path, name));
        if (runs.empty()) throw reports::ReportDataError("campaign '" + name + "': no done run with a strain in its time series");
        const auto rows = reports::build_transient_table(runs);
        write_table_and_figure(dir, "transient_" + name, reports::render_transient_markdown(rows),
                               reports::render_transient_csv(rows),
                               reports::transient_plot(runs, "After the start from the parents' final states, campaign " + name));
      }
      for (std::size_t k = 0; k < o.stops.size(); ++k) {
        const auto stop = critical_records_of(store, resolve_campaign(store, o.db_path, o.stops[k]), o.stops[k]);
        const auto start = critical_records_of(store, resolve_campaign(store, o.db_path, o.starts[k]), o.starts[k]);
        const auto table = reports::build_hysteresis_table(stop, start, o.hysteresis_estimate);
        write_table_and_figure(dir, "hysteresis_" + o.starts[k], reports::render_hysteresis_markdown(table),
                               reports::render_hysteresis_csv(table), reports::hysteresis_plot(table));
      }
      return 0;
    });
  });
}

namespace {

// --critical-from, for the reports that fit the flowing states' scaling laws.
void add_critical_from_option(CLI::App& report, ReportCommandOptions& o) {
  report.add_option("--critical-from", o.critical_from,
                    "Fit alpha and beta against this campaign's mu_c and phi_c wherever it has the same (mu_s, p_a, N), "
                    "e.g. a campaign of longer runs that brackets a transition the flowing states' campaign does not");
}

// --estimate: which estimator's values the table shows (docs/critical-values.md).
void add_estimate_option(CLI::App& report, ReportCommandOptions& o) {
  report.add_option("--estimate", o.estimate,
                    "Estimator of the critical values shown: bracket (the paper's: the midpoint of the arrested and "
                    "the flowing state point that bracket the transition, half their gap as the error), outcome_model "
                    "(probit over every run) or "
                    "arrest_time (censored fit of the arrest times); the models' errors are 68% half-widths")
      ->check(CLI::IsMember(reports::kEstimators))
      ->default_str("bracket");
}

// An option that may be given several times, each once with one value, kept in order.
CLI::Option* add_repeatable_option(CLI::App& report, const std::string& name, std::vector<std::string>& into,
                                   const std::string& help) {
  return report.add_option(name, into, help)->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

// --db and --campaign, as every report of one campaign takes them.
void add_database_options(CLI::App& report, ReportCommandOptions& o) {
  report.add_option("--db", o.db_path, "Results database (SQLite), opened read-only")->required();
  report.add_option("--campaign", o.campaign, "Campaign name (needed when the database holds several)");
}

}  // namespace

void add_report_commands(CLI::App& app, ReportCommandOptions& o) {
  CLI::App* report = app.add_subcommand("report", "Tables and figures from the results database");
  report->require_subcommand(1);
  CLI::App* critical = add_described_subcommand(
      *report, "critical", "The critical-value table of one or more campaigns",
      "The critical-value table: one row per (mu_s, p_a, N), values with errors, bounds when unbracketed");
  critical->add_option("--db", o.db_path, "Results database (SQLite), opened read-only")->required();
  add_repeatable_option(*critical, "--campaign", o.campaigns,
                       "Campaign name (needed when the database holds several); repeat it to table several "
                       "campaigns together, a campaign column first (md or csv), e.g. for a sensitivity study");
  critical->add_option("--format", o.format, "md (Markdown), csv or tex (LaTeX tabular)")->default_str("md");
  critical->add_option("--out", o.out, "Write the table to this file (atomically) instead of standard output");
  add_estimate_option(*critical, o);
  CLI::App* compare = add_described_subcommand(
      *report, "compare", "The critical values against published ones, with verdicts",
      "The critical values and flowing-state exponents against published ones (e.g. "
                 "configs/paper_values.json), with a verdict each: agrees when the error bars overlap");
  add_database_options(*compare, o);
  compare->add_option("--reference", o.reference, "Published values (JSON, documented in README.md)")->required();
  compare->add_option("--format", o.format, "md (Markdown) or csv")->default_str("md");
  add_critical_from_option(*compare, o);
  add_estimate_option(*compare, o);
  compare->add_option("--out", o.out, "Write the table to this file (atomically) instead of standard output");
  CLI::App* figures = add_described_subcommand(
      *report, "figures", "The paper's figures of a campaign (gnuplot, PNG and SVG)",
      "The figures (gnuplot, PNG and SVG): phase_diagram, phase_collapse, flow_rheology, contact_structure, "
      "critical_values, timeseries, arrest_time");
  add_database_options(*figures, o);
  figures->add_option("--out", o.figures_out, "Directory for the figures (created when missing)")->required();
  CLI::App* all = add_described_subcommand(
      *report, "all", "A campaign's whole report in one directory",
      "The whole report in one directory: README.md with the parameters, tables and figures; "
             "critical.md|csv|tex, flow_scaling.md|csv, figures/, and with --reference comparison.md|csv");
  add_database_options(*all, o);
  all->add_option("--out", o.figures_out, "Directory of the report, e.g. reports/NAME (replaced as a whole)")->required();
  all->add_option("--reference", o.reference,
                  "Published values to compare with (JSON, e.g. configs/paper_values.json): adds comparison.md|csv");
  add_critical_from_option(*all, o);
  CLI::App* sizes = add_described_subcommand(
      *report, "finite-size", "Critical values against N and their infinite-size limit",
      "One friction coefficient's critical values at every N the campaigns measured, and their limit "
                     "y(N) = y_inf + a N^-g with a profile-likelihood interval (docs/critical-values.md, section 8)");
  sizes->add_option("--db", o.db_path, "Results database (SQLite), opened read-only")->required();
  add_repeatable_option(*sizes, "--campaign", o.campaigns,
                    "A campaign whose boundaries at --mu-s enter (repeat it: e.g. a system-size study and a campaign "
                    "at the paper's N); default: the database's only campaign");
  sizes->add_option("--mu-s", o.mu_s, "The friction coefficient of the boundaries")->required()->check(CLI::Range(0.0, 1e4));
  sizes->add_option("--pressure", o.pressure, "Only the boundaries at this p_a (needed when they lie at several)")
      ->check(CLI::PositiveNumber);
  sizes->add_option("--quantity", o.quantities, "A critical value to extrapolate (repeatable): mu_c, phi_c, Z_c, ac_c, x_c")
      ->default_str("mu_c phi_c")
      ->check(CLI::IsMember({"mu_c", "phi_c", "Z_c", "ac_c", "x_c"}));
  sizes->add_option("--estimate", o.size_estimate,
                    "Estimator of each size's value: outcome_model (default), arrest_time or bracket (half the gap "
                    "taken as the error)")
      ->check(CLI::IsMember(reports::kEstimators))
      ->default_str("outcome_model");
  sizes->add_option("--exponent", o.exponent, "Fix the exponent g (default: fitted)")->check(CLI::PositiveNumber);
  sizes->add_option("--min-exponent", o.min_exponent, "Lower end of the fitted exponent's range")
      ->default_str("0.1")
      ->check(CLI::PositiveNumber);
  sizes->add_option("--max-exponent", o.max_exponent, "Upper end of the fitted exponent's range")
      ->default_str("3")
      ->check(CLI::PositiveNumber);
  sizes->add_option("--figures", o.size_figures,
                    "Also draw each quantity against N^-g with the fit and its limit (gnuplot) into this directory, "
                    "as finite_size_QUANTITY.png|svg");
  sizes->add_option("--format", o.format, "md (Markdown) or csv")->default_str("md");
  sizes->add_option("--out", o.out, "Write the table to this file (atomically) instead of standard output");
  CLI::App* hysteresis = add_described_subcommand(
      *report, "hysteresis", "mu_stop beside mu_start, and their difference",
      "mu_stop (a campaign from the dilute gas) beside mu_start (a campaign of protocol paths whose "
                    "arrested parents are loaded from rest) at every boundary both have, and mu_start - mu_stop "
                    "with its interval (docs/protocol-paths.md)");
  hysteresis->add_option("--db", o.db_path, "Results database (SQLite), opened read-only")->required();
  hysteresis->add_option("--stop", o.stop_campaign, "The campaign whose mu_c is mu_stop")->required();
  hysteresis->add_option("--start", o.start_campaign, "The campaign whose mu_c is mu_start")->required();
  hysteresis->add_option("--estimate", o.hysteresis_estimate, "Estimator: outcome_model (default), arrest_time or bracket")
      ->check(CLI::IsMember(reports::kEstimators))
      ->default_str("outcome_model");
  hysteresis->add_option("--format", o.format, "md (Markdown) or csv")->default_str("md");
  hysteresis->add_option("--out", o.out, "Write the table to this file (atomically) instead of standard output");
  CLI::App* paths = add_described_subcommand(
      *report, "paths", "The protocol paths' report: fabric, reversals, hysteresis",
      "The protocol paths' report: a^c/Z against mu per path, the transient after a reversal, and mu_start "
               "beside mu_stop (docs/protocol-paths.md)");
  paths->add_option("--db", o.db_path, "Results database (SQLite), opened read-only")->required();
  add_repeatable_option(*paths, "--path", o.paths,
                    "LABEL=CAMPAIGN whose arrested states enter the a^c/Z table (repeatable; the first is the "
                    "reference whose line the others are measured from, e.g. dilute=validation)");
  add_repeatable_option(*paths, "--reversal", o.reversals,
                    "A campaign of runs started from their parents' final states whose transient is drawn against "
                    "the strain (repeatable)");
  add_repeatable_option(*paths, "--stop", o.stops, "With --start: a campaign whose mu_c is mu_stop (repeatable, paired in order)");
  add_repeatable_option(*paths, "--start", o.starts, "With --stop: a campaign whose mu_c is mu_start, into hysteresis_START.*");
  paths->add_option("--estimate", o.hysteresis_estimate, "Estimator of mu_stop and mu_start: outcome_model (default), arrest_time or bracket")
      ->check(CLI::IsMember(reports::kEstimators))
      ->default_str("outcome_model");
  paths->add_option("--out", o.figures_out, "Directory for the tables and figures (created when missing; other files in it are kept)")
      ->required();
}

}  // namespace flowarrest::cli
