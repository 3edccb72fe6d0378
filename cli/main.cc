// flowarrest: the command-line program.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "campaign/analyze_lammps_command.h"
#include "campaign/campaign_command.h"
#include "campaign/dump_command.h"
#include "campaign/report_command.h"
#include "campaign/run_command.h"
#include "campaign/start_command.h"
#include "campaign/worker_command.h"
#include "engine/version.h"

namespace {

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

}  // namespace

int main(int argc, char** argv) {
  std::set_terminate(terminate_with_one_line);
  CLI::App app{
      "flowarrest: maps where sheared granular materials flow and where they arrest, with an "
      "embedded discrete-element (DEM) engine for frictional spheres in a periodic triclinic "
      "cell (LAMMPS gran/hooke/history contact law)."};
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
  app.set_version_flag("--version", std::string("flowarrest ") + flowarrest::kEngineVersion);
  app.require_subcommand(1);
  flowarrest::RunCommandOptions run_options;
  flowarrest::add_run_command(app, run_options);
  flowarrest::StartCommandOptions start_options;
  flowarrest::add_start_command(app, start_options);
  flowarrest::AnalyzeLammpsOptions analyze_options;
  flowarrest::add_analyze_lammps_command(app, analyze_options);
  flowarrest::CampaignCommandOptions campaign_options;
  flowarrest::QueryCommandOptions query_options;
  flowarrest::add_campaign_commands(app, campaign_options, query_options);
  flowarrest::DumpCommandOptions dump_options;
  flowarrest::add_dump_commands(*app.get_subcommand("campaign"), dump_options);
  flowarrest::ReportCommandOptions report_options;
  flowarrest::add_report_commands(app, report_options);
  flowarrest::WorkerCommandOptions worker_options;
  flowarrest::add_worker_command(app, worker_options);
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
  if (app.got_subcommand("run")) return flowarrest::run_command(run_options);
  if (app.got_subcommand("start")) return flowarrest::start_command(start_options);
  if (app.got_subcommand("analyze-lammps")) return flowarrest::analyze_lammps_command(analyze_options);
  if (app.got_subcommand("query")) return flowarrest::query_command(query_options);
  if (app.got_subcommand("worker")) return flowarrest::worker_command(worker_options);
  if (CLI::App* report = app.get_subcommand("report"); report->parsed()) {
    if (report->got_subcommand("critical")) return flowarrest::report_critical(report_options);
    if (report->got_subcommand("figures")) return flowarrest::report_figures(report_options);
    if (report->got_subcommand("all")) return flowarrest::report_all(report_options);
    if (report->got_subcommand("compare")) return flowarrest::report_compare(report_options);
  }
  if (CLI::App* campaign = app.get_subcommand("campaign"); campaign->parsed()) {
    if (campaign->got_subcommand("launch")) return flowarrest::campaign_launch(campaign_options);
    if (campaign->got_subcommand("resume")) return flowarrest::campaign_resume(campaign_options);
    if (campaign->got_subcommand("status")) return flowarrest::campaign_status(campaign_options);
    if (campaign->got_subcommand("sync")) return flowarrest::campaign_sync(campaign_options);
    if (campaign->got_subcommand("dump")) return flowarrest::campaign_dump(dump_options);
    if (campaign->got_subcommand("restore")) return flowarrest::campaign_restore(dump_options);
  }
  return 2;
}

}  // namespace
