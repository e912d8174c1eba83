// granmod export-vtk: a packing as ParaView files (particles, contacts, cell).
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/interop/vtk.hpp"
#include "granmod/io/writable.hpp"

namespace granmod::cli {
namespace {

struct ExportVtkArguments {
  std::string file;
  std::string out_dir;
  std::string name;
  std::string encoding = "ascii";
};

int run_export_vtk(const ExportVtkArguments& a) {
  dem::PackingData data;
  as_input_error([&] { data = dem::read_packing(a.file); });  // its errors name the file
  const std::string name = a.name.empty() ? std::filesystem::path(a.file).stem().string() : a.name;
  if (name.find('/') != std::string::npos || name.empty()) throw UsageError("--name: a file stem, without '/'");
  const bool binary = parse_choice("--encoding", a.encoding, {"ascii", "binary"}) == "binary";
  io::require_writable_folder("--out", a.out_dir);
  dem::MeasuredScene state;
  as_input_error([&] { state = dem::measure_scene(data.scene); }, a.file + ": ");
  std::vector<std::string> files;
  try {
    io::FileSet set(a.out_dir);
    files = interop::add_vtk_state(
        set, {name, &state, {}, {}, {}, binary ? interop::VtkEncoding::binary : interop::VtkEncoding::ascii});
    interop::add_vtk_collection(set, name + ".pvd", {files});
    set.commit();
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--out: ") + error.what());
  }
  std::cout << "wrote " << a.out_dir << "/" << name << ".pvd (" << state.scene.particles.size() << " particles, "
            << state.contacts.size() << " contacts): " << files[0] << ", " << files[1] << ", " << files[2] << "\n"
            << "open in ParaView: paraview " << a.out_dir << "/" << name << ".pvd\n";
  return 0;
}

}  // namespace

Command export_vtk_command() {
  auto a = std::make_shared<ExportVtkArguments>();
  Command command(
      "export-vtk",
      "Write a packing as ParaView files (VTK XML PolyData, ASCII or binary, full precision): NAME_particles.vtp\n"
      "(centres with id, radius, velocity, angular_velocity, force = net contact force, coordination,\n"
      "rattler), NAME_contacts.vtp (one line per contact along its branch vector, with normal_force,\n"
      "tangential_force, force, overlap, the two ids), NAME_cell.vtp (the periodic cell's edges) and\n"
      "NAME.pvd, which opens all three. In ParaView, Glyph the particles with Sphere scaled by radius,\n"
      "and Tube the contacts scaled by normal_force for the force network. Units SI.");
  command.option("FILE", a->file, "Packing file").required();
  command.option("--out", a->out_dir, "Directory to write into (created if need be)").required();
  command.option("--name", a->name, "File stem; default the packing file's");
  command
      .option("--encoding", a->encoding,
              "ascii (text, exact digits) or binary (base64 of the raw values, exact: about 0.6 of ASCII's bytes for "
              "contacts)")
      .show_default();
  command.run = [a] { return run_export_vtk(*a); };
  return command;
}

}  // namespace granmod::cli
