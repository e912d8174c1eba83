// granmod export-xyz: a packing as one extended XYZ frame, for ASE, OVITO and VMD.
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/interop/extxyz.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/writable.hpp"

namespace granmod::cli {
namespace {

struct ExportXyzArguments {
  std::string file;
  std::string out;
};

int run_export_xyz(const ExportXyzArguments& a) {
  io::require_writable_file("--out", a.out);
  dem::PackingData data;
  as_input_error([&] { data = dem::read_packing(a.file); });  // its errors name the file
  dem::MeasuredScene state;
  as_input_error([&] { state = dem::measure_scene(data.scene); }, a.file + ": ");
  try {
    // The positions as the file holds them (measure_scene's are wrapped again, to the last bit).
    io::write_file_atomically(a.out, interop::extxyz_text(data.scene, state));
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--out: ") + error.what());
  }
  std::cout << "wrote " << a.out << " (" << state.scene.particles.size() << " particles, extended XYZ)\n";
  return 0;
}

}  // namespace

Command export_xyz_command() {
  auto a = std::make_shared<ExportXyzArguments>();
  Command command("export-xyz",
                  "Write a packing as an extended XYZ frame (ASE's ase.io.read, OVITO, VMD): Lattice with the cell\n"
                  "vectors as rows, pbc \"T T T\", the material and friction as keys, and per particle species X,\n"
                  "pos, radius, id, velo, angular_velocity and coordination (its contacts). SI units, exact digits,\n"
                  "so `granmod import FILE.xyz` reads the same particles back; the tangential springs are not in\n"
                  "it (the packing file keeps them).");
  command.option("FILE", a->file, "Packing file").required();
  command.option("--out", a->out, "The .xyz file to write").required();
  command.run = [a] { return run_export_xyz(*a); };
  return command;
}

}  // namespace granmod::cli
