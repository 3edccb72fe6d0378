// flowarrest: the command-line program.
#include <CLI/CLI.hpp>
#include <iostream>

#include "campaign/run_command.h"
#include "engine/version.h"

int main(int argc, char** argv) {
  CLI::App app{
      "flowarrest: maps where sheared granular materials flow and where they arrest, with an "
      "embedded discrete-element (DEM) engine for frictional spheres in a periodic triclinic "
      "cell (LAMMPS gran/hooke/history contact law)."};
  app.set_version_flag("--version", std::string("flowarrest ") + flowarrest::kEngineVersion);
  app.require_subcommand(1);
  flowarrest::RunCommandOptions run_options;
  flowarrest::add_run_command(app, run_options);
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
    std::cerr << "error: " << e.what() << " (see flowarrest --help)\n";
    return 2;
  }
  if (app.got_subcommand("run")) return flowarrest::run_command(run_options);
  return 2;
}
