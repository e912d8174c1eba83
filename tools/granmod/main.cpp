// granmod: the command-line tool over the theory, stats and DEM libraries.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "scene_file.hpp"

namespace {

using granmod::cli::Command;

// The one place the command line meets CLI11 (commands.hpp says why).
CLI::App* add_parser(CLI::App& app, const Command& command) {
  CLI::App* parser = app.add_subcommand(command.name, command.description);
  for (const auto& option : command.options) {
    CLI::Option* added = option.text ? parser->add_option(option.name, *option.text, option.help)
                                     : parser->add_flag(option.name, *option.flag, option.help);
    if (option.shows_default) added->capture_default_str();
    if (option.is_required) added->required();
    // No option takes an empty value (`--vtk ''` wrote nothing and said nothing): a typo, or a
    // shell variable that was never set, is refused rather than read as "not given".
    if (option.text) {
      added->check(CLI::Validator(
          [](std::string& value) { return value.empty() ? std::string("given an empty value") : std::string(); }, "",
          "non-empty"));
    }
  }
  return parser;
}

// A first word that names no command (a typo, a command of another tool), named back with the
// commands there are; empty when it is an option or a command.
std::string unknown_command(int argc, char** argv, const std::vector<Command>& commands) {
  if (argc < 2 || argv[1][0] == '-') return {};
  const std::string word = argv[1];
  std::string names;
  for (const Command& command : commands) {
    if (command.name == word) return {};
    names += (names.empty() ? "" : ", ") + command.name;
  }
  return "unknown command '" + word + "'; the commands are " + names + " (see --help)";
}

// Whether a file the command writes goes to standard output ("--out -", "--histogram -",
// "--dos-csv -", "--contact-ratios -"); the command's messages then go to standard error, so that the file is all
// standard output holds. Two files there are refused.
std::string standard_output_option(int argc, char** argv) {
  std::string taken;
  for (int k = 1; k + 1 < argc; ++k) {
    const std::string option = argv[k];
    if ((option == "--out" || option == "--histogram" || option == "--dos-csv" || option == "--contact-ratios") &&
        std::string(argv[k + 1]) == "-") {
      if (!taken.empty())
        throw granmod::cli::UsageError(option + ": " + taken + " already writes to standard output ('-')");
      taken = option;
    }
  }
  return taken;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace granmod::cli;
  CLI::App app{"granmod " GRANMOD_VERSION
               ": elasticity of granular sphere packings (theory, statistics, verification DEM).\n"
               "Units are SI throughout: Pa, m, N, N/m.",
               "granmod"};
  app.set_version_flag("-V,--version", std::string("granmod ") + GRANMOD_VERSION);
  app.require_subcommand(1);
  std::vector<Command> commands;
  commands.push_back(predict_command());
  commands.push_back(fit_forces_command());
  commands.push_back(fit_theory_command());
  commands.push_back(pack_command());
  commands.push_back(advance_command());
  commands.push_back(export_lammps_command());
  commands.push_back(probe_command());
  commands.push_back(sweep_command());
  commands.push_back(import_command());
  commands.push_back(export_vtk_command());
  commands.push_back(export_xyz_command());
  commands.push_back(import_probe_command());
  commands.push_back(modes_command());
  if (const std::string unknown = unknown_command(argc, argv, commands); !unknown.empty()) {
    std::cerr << "granmod: " << unknown << '\n';
    return 2;
  }
  std::vector<CLI::App*> parsers;
  for (Command& command : commands) command.takes_config_file();
  for (const Command& command : commands) parsers.push_back(add_parser(app, command));

  std::string command_name = "granmod";
  try {
    // A scene or config file sets the command's options first; the flags parsed after it override it.
    for (Command& command : commands) {
      if (argc >= 2 && command.name == argv[1] && command.scene_file) {
        command_name = "granmod " + command.name;
        if (const SceneFileArgument file = scene_file_argument(argc, argv); !file.option.empty())
          apply_scene_file(file, command, commands);
      }
    }
    app.parse(argc, argv);
    if (!standard_output_option(argc, argv).empty()) std::cout.rdbuf(std::cerr.rdbuf());
    for (std::size_t c = 0; c < commands.size(); ++c) {
      if (parsers[c]->parsed()) {
        command_name = "granmod " + commands[c].name;
        const int status = commands[c].run();
        // A table lost to a full disk or a closed pipe is a failed run, not a quiet success.
        std::cout.flush();
        if (!std::cout) {
          std::cerr << command_name << ": error: cannot write the standard output (" << std::strerror(errno) << ")\n";
          return 1;
        }
        return status;
      }
    }
    return 0;
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);  // --help, --version
    for (std::size_t c = 0; c < commands.size(); ++c) {
      if (parsers[c]->parsed()) command_name = "granmod " + commands[c].name;
    }
    std::cerr << command_name << ": " << error.what() << " (see --help)\n";
    return 2;
  } catch (const granmod::InputError& error) {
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
