// granmod export-lammps: the same scene as a LAMMPS data file and input script, so one packing
// runs in both codes (same contact law, material and time step).
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/interop/lammps_deck.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/file_set.hpp"
#include "granmod/io/writable.hpp"

namespace granmod::cli {
namespace {

using namespace granmod::dem;

struct ExportArguments {
  std::string file;
  std::string out_dir;
  std::string dt;
  std::string steps = "1000";
  std::string style = "granular";
  std::string probe;
  std::string strain;
  std::string tolerance = "1e-4";
  std::string max_steps = "2e6";
};

int run_export(const ExportArguments& a) {
  const auto style = parse_choice("--style", a.style, {"granular", "gran/hertz/history"}) == "granular"
                         ? interop::LammpsPairStyle::granular
                         : interop::LammpsPairStyle::gran_hertz_history;
  std::optional<interop::LammpsProbeDeck> probe;
  if (!a.probe.empty()) {
    probe = interop::LammpsProbeDeck{
        parse_choice("--probe", a.probe, {"volume", "shear"}) == "volume" ? ProbeMode::volume : ProbeMode::shear, 0.0,
        parse_in_open_interval("--tolerance", a.tolerance, 0.0, 1.0, "(0, 1)"),
        static_cast<long long>(parse_whole_number("--max-steps", a.max_steps, 1, 1e12))};
    if (!a.strain.empty()) {
      probe->strain = parse_number("--strain", a.strain);
      if (probe->strain == 0 || std::abs(probe->strain) >= 0.1) {
        throw UsageError("--strain: must be non-zero with |strain| < 0.1, got '" + a.strain + "'");
      }
    }
  } else if (!a.strain.empty()) {
    throw UsageError("--strain: only with --probe");
  }
  const double steps = parse_number("--steps", a.steps);
  if (steps < 1 || steps != std::floor(steps))
    throw UsageError("--steps: must be a whole number >= 1, got '" + a.steps + "'");
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  const Scene& scene = data.scene;
  double dt = 0.0;
  if (a.dt.empty()) {
    dt = 0.2 * Engine<FrictionlessHertz>(scene, {}).critical_time_step();
    if (!std::isfinite(dt)) throw UsageError("--dt: the packing has no contacts to set a time step from; give --dt");
  } else {
    dt = parse_number("--dt", a.dt);
    if (!(dt > 0)) throw UsageError("--dt: must be > 0 s, got '" + a.dt + "'");
  }
  io::require_writable_folder("--out", a.out_dir);
  if (probe) {
    const ProbeMode mode = probe->mode;
    if (probe->strain == 0) {
      with_option(a.file, [&] { probe->strain = default_probe_strain(scene, mode); });
    } else {
      double floor = 0;
      with_option(a.file, [&] { floor = smallest_probe_strain(scene, mode); });
      if (std::abs(probe->strain) < floor) {
        throw UsageError("--strain: " + exact(probe->strain) + " is lost in the stress's round-off on " + a.file +
                         ": use |strain| >= " + exact(floor));
      }
    }
  }
  const interop::LammpsFrame frame = interop::lammps_frame(scene.cell);
  const interop::LammpsProvenance provenance{GRANMOD_VERSION, a.file};
  try {
    // One set: a deck without --probe removes an earlier run's probe files, so that in.probe
    // and probe.json never describe another packing than packing.data.
    io::FileSet set(a.out_dir, interop::lammps_files);
    interop::add_lammps_files(set, scene, style, dt, static_cast<long long>(steps), probe, provenance);
    set.commit();
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--out: ") + error.what());
  }
  std::cout << "wrote " << a.out_dir << "/packing.data, packing.dump (the same state as a dump custom) and in.granmod ("
            << interop::to_string(style) << ", dt = " << exact(dt) << " s, " << static_cast<long long>(steps)
            << " steps" << (frame.triclinic() ? ", triclinic cell" : "") << ")\n"
            << "run: cd " << a.out_dir << " && lmp -in in.granmod\n";
  if (probe) {
    std::cout << "probe deck: " << a.out_dir << "/in.probe (" << a.probe << ", strain " << exact(probe->strain)
              << ", balance " << exact(probe->tolerance) << "); run: cd " << a.out_dir
              << " && mpirun -np 2 lmp -in in.probe, then granmod import-probe " << a.out_dir << "\n";
  }
  return 0;
}

}  // namespace

Command export_lammps_command() {
  auto a = std::make_shared<ExportArguments>();
  Command command("export-lammps",
                  "Write a packing as a LAMMPS data file (atom_style sphere, full precision; a triclinic box\n"
                  "when the cell is sheared), the same state as a dump custom snapshot (packing.dump: OVITO,\n"
                  "read_dump, granmod import) and an input script for the same scene, contact law, material\n"
                  "and time step. The tangential spring history is not carried over.");
  command.option("FILE", a->file, "Packing file").required();
  command.option("--out", a->out_dir, "Directory to write packing.data, packing.dump and in.granmod into").required();
  command.option("--dt", a->dt, "Time step in s; default 0.2 sqrt(m*/K_N) of the stiffest contact");
  command.option("--steps", a->steps, "Steps in the input script's run").show_default();
  command.option("--style", a->style, "granular (hertz/material + mindlin/force) or gran/hertz/history").show_default();
  command.option("--probe", a->probe,
                 "Also write in.probe and probe.json: the strain probe (volume or shear) run by LAMMPS, its\n"
                 "states R, F, B dumped for granmod import-probe");
  command.option("--strain", a->strain,
                 "The probe's compression-positive strain; default the size that changes the stress by about 1 % of p");
  command
      .option("--tolerance", a->tolerance,
              "The probe's balance: largest net force (and torque / R) / mean contact force")
      .show_default();
  command.option("--max-steps", a->max_steps, "Steps allowed per relaxation in the probe deck").show_default();
  command.run = [a] { return run_export(*a); };
  return command;
}

}  // namespace granmod::cli
