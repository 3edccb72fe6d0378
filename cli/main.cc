// flowarrest: the command-line program.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli/analyze_lammps_command.h"
#include "cli/campaign_command.h"
#include "cli/dump_command.h"
#include "cli/query_command.h"
#include "cli/report_command.h"
#include "cli/run_command.h"
#include "cli/start_command.h"
#include "cli/worker_command.h"
#include "engine/simd_levels.h"
#include "engine/version.h"

namespace {

namespace cli = flowarrest::cli;

// CLI11 checks for a missing subcommand before it reports unexpected arguments, so a
// mistyped subcommand or option would read "A subcommand is required"; name it instead.
std::string parse_error_message(const CLI::App& app, const CLI::ParseError& e) {
  const std::vector<std::string> extras = app.remaining();
  if (dynamic_cast<const CLI::RequiredError*>(&e) && app.get_subcommands().empty() &&
      !extras.empty()) {
    const std::string& word = extras.front();
    return (word.starts_with("-") ? "unknown option '" : "unknown subcommand '") + word + "'";
  }
  return e.what();
}

// Every command turns bad input into one line and status 2 itself; anything that still
// escapes is a defect of ours, not the user's, and gets one line and status 1, never the
// runtime's abort (a signal and a core dump).
void write_internal_error(const char* what) {
  std::string line = "error: internal error: ";
  line += what;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  line += "\n";
  (void)!::write(STDERR_FILENO, line.data(), line.size());
}

// std::terminate is reached without unwinding to main: an exception thrown through a
// noexcept function or a destructor, or in another thread.
[[noreturn]] void terminate_with_one_line() {
  try {
    if (const std::exception_ptr e = std::current_exception()) std::rethrow_exception(e);
    write_internal_error("terminated without an exception");
  } catch (const std::exception& e) {
    write_internal_error(e.what());
  } catch (...) {
    write_internal_error("an exception of unknown type");
  }
  ::_exit(1);
}

int dispatch(CLI::App& app, int argc, char** argv);

// The version, and what a binary copied to another machine needs to be told apart by: its
// build type and the instruction-set levels its hot loops were compiled for.
std::string version_text() {
  const flowarrest::SimdLevels simd = flowarrest::simd_levels();
  std::string compiled;
  for (const std::string& level : simd.compiled) compiled += (compiled.empty() ? "" : ", ") + level;
  const std::string type = FLOWARREST_BUILD_TYPE;
  return std::string("flowarrest ") + flowarrest::kEngineVersion + "\nbuild type: " + (type.empty() ? "unspecified" : type) +
         "\nSIMD levels compiled in: " + compiled + "\nrunning here: " + simd.running;
}

}  // namespace

int main(int argc, char** argv) {
  std::set_terminate(terminate_with_one_line);
  CLI::App app{"flowarrest: where sheared granular materials flow and where they arrest"};
  app.footer(
      "\nCampaigns over (mu_s, tau_a/p_a, seed) run by an embedded discrete-element engine for\n"
      "frictional spheres in a periodic triclinic cell (the LAMMPS gran/hooke/history contact law),\n"
      "recorded in SQLite, with critical values and reports. `flowarrest SUBCOMMAND --help` gives\n"
      "each subcommand's details.");
  try {
    return dispatch(app, argc, argv);
  } catch (const std::exception& e) {
    write_internal_error(e.what());
  } catch (...) {
    write_internal_error("an exception of unknown type");
  }
  return 1;
}

namespace {

int dispatch(CLI::App& app, int argc, char** argv) {
  app.set_version_flag("--version", version_text());
  app.require_subcommand(1);
  cli::RunCommandOptions run_options;
  cli::add_run_command(app, run_options);
  cli::StartCommandOptions start_options;
  cli::add_start_command(app, start_options);
  cli::AnalyzeLammpsOptions analyze_options;
  cli::add_analyze_lammps_command(app, analyze_options);
  cli::CampaignCommandOptions campaign_options;
  cli::add_campaign_commands(app, campaign_options);
  cli::QueryCommandOptions query_options;
  cli::add_query_command(app, query_options);
  cli::DumpCommandOptions dump_options;
  cli::add_dump_commands(*app.get_subcommand("campaign"), dump_options);
  cli::ReportCommandOptions report_options;
  cli::add_report_commands(app, report_options);
  cli::WorkerCommandOptions worker_options;
  cli::add_worker_command(app, worker_options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line and status 2 for every command-line mistake, like every other bad input.
    std::cerr << "error: " << parse_error_message(app, e) << " (see flowarrest --help)\n";
    return 2;
  }
  if (app.got_subcommand("run")) return cli::run_command(run_options);
  if (app.got_subcommand("start")) return cli::start_command(start_options);
  if (app.got_subcommand("analyze-lammps")) return cli::analyze_lammps_command(analyze_options);
  if (app.got_subcommand("query")) return cli::query_command(query_options);
  if (app.got_subcommand("worker")) return cli::worker_command(worker_options);
  if (CLI::App* report = app.get_subcommand("report"); report->parsed()) {
    if (report->got_subcommand("critical")) return cli::report_critical(report_options);
    if (report->got_subcommand("figures")) return cli::report_figures(report_options);
    if (report->got_subcommand("all")) return cli::report_all(report_options);
    if (report->got_subcommand("compare")) return cli::report_compare(report_options);
    if (report->got_subcommand("finite-size")) return cli::report_finite_size(report_options);
    if (report->got_subcommand("hysteresis")) return cli::report_hysteresis(report_options);
    if (report->got_subcommand("paths")) return cli::report_paths(report_options);
  }
  if (CLI::App* campaign = app.get_subcommand("campaign"); campaign->parsed()) {
    if (campaign->got_subcommand("launch")) return cli::campaign_launch(campaign_options);
    if (campaign->got_subcommand("resume")) return cli::campaign_resume(campaign_options);
    if (campaign->got_subcommand("status")) return cli::campaign_status(campaign_options);
    if (campaign->got_subcommand("sync")) return cli::campaign_sync(campaign_options);
    if (campaign->got_subcommand("dump")) return cli::campaign_dump(dump_options);
    if (campaign->got_subcommand("restore")) return cli::campaign_restore(dump_options);
  }
  return 2;
}

}  // namespace
