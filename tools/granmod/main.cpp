// granmod: the command-line tool over the theory, stats and DEM libraries.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/theory/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{"granmod " GRANMOD_VERSION
               ": elasticity of granular sphere packings (theory, statistics, verification DEM).\n"
               "Units are SI throughout: Pa, m, N, N/m.",
               "granmod"};
  app.set_version_flag("--version", std::string("granmod ") + GRANMOD_VERSION);
  app.require_subcommand(1);
  std::vector<granmod::cli::Command> commands{
      granmod::cli::add_predict_command(app),     granmod::cli::add_fit_forces_command(app),
      granmod::cli::add_fit_theory_command(app),  granmod::cli::add_pack_command(app),
      granmod::cli::add_advance_command(app),     granmod::cli::add_export_lammps_command(app),
      granmod::cli::add_probe_command(app),       granmod::cli::add_sweep_command(app),
      granmod::cli::add_import_command(app),      granmod::cli::add_export_vtk_command(app),
      granmod::cli::add_import_probe_command(app)};

  std::string command_name = "granmod";
  try {
    app.parse(argc, argv);
    for (const auto& command : commands) {
      if (command.app->parsed()) {
        command_name = "granmod " + command.app->get_name();
        return command.run();
      }
    }
    return 0;
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);  // --help, --version
    for (const auto& command : commands) {
      if (command.app->parsed()) command_name = "granmod " + command.app->get_name();
    }
    std::cerr << command_name << ": " << error.what() << " (see --help)\n";
    return 2;
  } catch (const granmod::cli::UsageError& error) {
    std::cerr << command_name << ": " << error.what() << '\n';
    return 2;
  } catch (const granmod::InvalidArgument& error) {
    std::cerr << command_name << ": " << error.what() << '\n';
    return 2;
  } catch (const std::exception& error) {
    std::cerr << command_name << ": error: " << error.what() << '\n';
    return 1;
  }
}
