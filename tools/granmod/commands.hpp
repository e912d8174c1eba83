#pragma once
// Each subcommand describes itself as data: its name, its help, its options bound to the text
// and flags of its arguments, and how to run it. main.cpp alone turns these into the parser
// (CLI11 is header-only: it cost each command file about 7 s of its 14-16 s of compilation,
// bench/README.md), and the commands know nothing of the parser.
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace granmod::cli {

struct CommandOption {
  std::string name;             // "--p0", or "FILE" for a positional argument
  std::string* text = nullptr;  // an option's value, read as text (the command parses it)
  bool* flag = nullptr;         // or a flag's
  std::string help;
  bool is_required = false;
  bool shows_default = false;  // the help shows the value the text holds before parsing

  CommandOption& required() {
    is_required = true;
    return *this;
  }
  CommandOption& show_default() {
    shows_default = true;
    return *this;
  }
};

struct Command {
  Command(std::string command_name, std::string help) : name(std::move(command_name)), description(std::move(help)) {}

  // The returned reference is for chaining only (.required(), .show_default()); the next
  // option may move it.
  CommandOption& option(std::string option_name, std::string& target, std::string help) {
    return options.emplace_back(CommandOption{std::move(option_name), &target, nullptr, std::move(help)});
  }
  CommandOption& flag(std::string flag_name, bool& target, std::string help) {
    return options.emplace_back(CommandOption{std::move(flag_name), nullptr, &target, std::move(help)});
  }

  /// Adds --scene FILE: a TOML file of this command's options (scene_file.hpp), which main
  /// reads before the command line so that the flags given override it. Its path goes into
  /// `target` (for the provenance), as does --config's.
  void takes_scene_file(std::string& target) {
    scene_file = &target;
    option("--scene", target,
           "A TOML file of options ([material], [sizes], [preparation], [probe], [sweep]; keys named as the "
           "flags with _ for -; docs/scenes.md); flags given on the command line override it");
  }

  /// Adds --config FILE, which every command takes: the scene file's reader for any of this
  /// command's options (keys named as the flags, with _ for -, in any table; a key that is
  /// another command's option is left for it, so one file can serve several commands).
  void takes_config_file() {
    if (!scene_file) {
      config_file = std::make_shared<std::string>();
      scene_file = config_file.get();
    }
    option("--config", *scene_file,
           "A TOML file of this command's options (keys named as the flags without -- and with _ for -, in any "
           "table: docs/scenes.md); flags given on the command line override it");
  }

  std::string name;
  std::string description;
  std::vector<CommandOption> options;
  std::string* scene_file = nullptr;         // the command's own field, or config_file
  std::shared_ptr<std::string> config_file;  // --config's path where the command keeps none
  std::function<int()> run;                  // exit status; throws UsageError for bad input
};

Command predict_command();
Command fit_forces_command();
Command fit_theory_command();
Command pack_command();
Command advance_command();
Command export_lammps_command();
Command import_command();
Command export_vtk_command();
Command export_xyz_command();
Command import_probe_command();
Command probe_command();
Command sweep_command();
Command modes_command();

}  // namespace granmod::cli
