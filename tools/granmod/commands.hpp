#pragma once
// Each subcommand registers its options on the top-level app and returns how to run it.
#include <CLI/CLI.hpp>
#include <functional>

namespace granmod::cli {

struct Command {
  CLI::App* app;
  std::function<int()> run;  // exit status; throws UsageError for bad input
};

Command add_predict_command(CLI::App& parent);
Command add_fit_forces_command(CLI::App& parent);
Command add_fit_theory_command(CLI::App& parent);
Command add_pack_command(CLI::App& parent);
Command add_advance_command(CLI::App& parent);
Command add_export_lammps_command(CLI::App& parent);
Command add_import_command(CLI::App& parent);
Command add_export_vtk_command(CLI::App& parent);
Command add_import_probe_command(CLI::App& parent);
Command add_probe_command(CLI::App& parent);
Command add_sweep_command(CLI::App& parent);

}  // namespace granmod::cli
