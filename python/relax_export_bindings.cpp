// granmod.relax, export_vtk and export_lammps: a Packing brought to static balance (what `import
// --relax` and `--p0` do), and a Packing as ParaView files and as LAMMPS's (what `export-vtk`
// and `export-lammps` write).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/engine.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/interop/lammps_deck.hpp"
#include "granmod/interop/vtk.hpp"
#include "granmod/io/file_set.hpp"
#include "granmod/workflows/make_packing.hpp"
#include "granmod/workflows/relax_imported.hpp"
#include "module_support.hpp"

namespace granmod::python {
namespace {

// relax(packing, *, p0=None, tolerance=1e-4, max_steps=2e6, threads=1): a new Packing in
// balance; its provenance says how (the packing's own, under "before").
std::shared_ptr<Packing> relax(const Packing& packing, std::optional<double> p0, double tolerance, double max_steps,
                               int threads) {
  const dem::Scene scene = validated_copy(packing);
  workflows::RelaxRequest request;
  request.relax = true;
  request.tolerance = in_open_interval("tolerance", tolerance, 0.0, 1.0);
  if (!(max_steps >= 1 && max_steps <= 1e12 && max_steps == std::floor(max_steps)))
    throw py::value_error("max_steps: must be a whole number in [1, 1e12], got " + format_number(max_steps));
  request.max_steps = static_cast<std::uint64_t>(max_steps);
  request.threads = thread_count(threads);
  if (p0) {
    double diameter = 0.0;
    for (double r : scene.particles.radius) diameter += 2 * r / static_cast<double>(scene.particles.size());
    const theory::Material& grains = scene.material.elastic;
    const double largest = workflows::largest_relaxation_pressure(
        theory::Material(grains.shear_modulus(), grains.poisson_ratio(), diameter));
    if (!(*p0 > 0 && *p0 <= largest))
      throw py::value_error("p0: must be in (0, " + format_number(largest) + "] Pa for these spheres, got " +
                            format_number(*p0));
    request.pressure = p0;
  }
  workflows::RelaxedImport result;
  {
    py::gil_scoped_release release;
    result = with_name(packing.name(), [&] { return workflows::relax_imported(scene, request); });
  }
  nlohmann::ordered_json provenance = {
      {"command", "relax"},
      {"contact_law", dem::to_string(result.law)},
      {"as_read", workflows::measurement_json(result.as_read)},
      {"relaxation", workflows::to_json(*result.relaxation)},
      {"relaxed", workflows::measurement_json(*result.relaxed)},
      {"before",
       nlohmann::ordered_json::parse(packing.data.provenance_json.empty() ? "{}" : packing.data.provenance_json)}};
  auto relaxed = std::make_shared<Packing>();
  relaxed->data = dem::parse_packing(dem::packing_text(result.state, provenance.dump()), "relax");
  return relaxed;
}

// export_vtk(packing, folder, *, name="packing", encoding="ascii"): the files written.
std::vector<std::string> export_vtk(const Packing& packing, const py::object& folder_object, const std::string& name,
                                    const std::string& encoding) {
  if (name.empty() || name.find('/') != std::string::npos) throw py::value_error("name: a file stem, without '/'");
  if (encoding != "ascii" && encoding != "binary")
    throw py::value_error("encoding: must be ascii or binary, got '" + encoding + "'");
  const std::string folder = writable_path("folder", folder_object, true);
  const dem::Scene scene = validated_copy(packing);
  const auto state = with_name(packing.name(), [&] { return dem::measure_scene(scene); });
  io::FileSet set(folder);
  auto files = interop::add_vtk_state(
      set,
      {name, &state, {}, {}, {}, encoding == "binary" ? interop::VtkEncoding::binary : interop::VtkEncoding::ascii});
  interop::add_vtk_collection(set, name + ".pvd", {files});
  set.commit();
  files.push_back(name + ".pvd");
  return files;
}

// export_lammps(packing, folder, *, dt=None, steps=1000, style="granular"): the files written.
std::vector<std::string> export_lammps(const Packing& packing, const py::object& folder_object,
                                       std::optional<double> dt, double steps, const std::string& style_name) {
  if (style_name != "granular" && style_name != "gran/hertz/history")
    throw py::value_error("style: must be granular or gran/hertz/history, got '" + style_name + "'");
  if (!(steps >= 1 && steps <= 1e15 && steps == std::floor(steps)))
    throw py::value_error("steps: must be a whole number in [1, 1e15], got " + format_number(steps));
  const std::string folder = writable_path("folder", folder_object, true);
  const dem::Scene scene = validated_copy(packing);
  const double step = dt.value_or(0.2 * dem::Engine<dem::FrictionlessHertz>(scene, {}).critical_time_step());
  if (!(step > 0 && std::isfinite(step)))
    throw py::value_error("dt: must be > 0 s (a packing without contacts needs it given), got " + format_number(step));
  const auto style =
      style_name == "granular" ? interop::LammpsPairStyle::granular : interop::LammpsPairStyle::gran_hertz_history;
  const interop::LammpsProvenance provenance{GRANMOD_VERSION, packing.source.empty() ? "Python" : packing.source};
  io::FileSet set(folder, interop::lammps_files);
  interop::add_lammps_files(set, scene, style, step, static_cast<long long>(steps), std::nullopt, provenance);
  set.commit();
  return {"packing.data", "packing.dump", "in.granmod"};
}

}  // namespace

void bind_relax_and_export(py::module_& m) {
  m.def("export_lammps", &export_lammps, py::arg("packing"), py::arg("folder"), py::kw_only(),
        py::arg("dt") = py::none(), py::arg("steps") = 1000.0, py::arg("style") = "granular",
        "Writes a Packing for LAMMPS into `folder` (`granmod export-lammps`, without its probe deck):\n"
        "packing.data, packing.dump (the same state as a dump custom snapshot) and in.granmod (plain\n"
        "dynamics, `steps` steps of dt s, default 0.2 sqrt(m*/K_N) of the stiffest contact, pair style\n"
        "'granular' or 'gran/hertz/history'). Returns the file names.");
  m.def("relax", &relax, py::arg("packing"), py::kw_only(), py::arg("p0") = py::none(), py::arg("tolerance") = 1e-4,
        py::arg("max_steps") = 2e6, py::arg("threads") = 1,
        "A new Packing brought to static balance under its own law (`granmod import --relax`): at its\n"
        "cell by FIRE, or with p0 (Pa) under that isotropic pressure, the cell moving too (frictionless:\n"
        "the enthalpy minimised). tolerance: the backbone's largest net force over the mean contact\n"
        "force. Its provenance: relaxation (kind, steps, converged, displacements), as_read, relaxed.");
  m.def("export_vtk", &export_vtk, py::arg("packing"), py::arg("folder"), py::kw_only(), py::arg("name") = "packing",
        py::arg("encoding") = "ascii",
        "Writes a Packing as ParaView files into `folder` (`granmod export-vtk`): NAME_particles.vtp,\n"
        "NAME_contacts.vtp, NAME_cell.vtp and NAME.pvd; encoding 'ascii' or 'binary' (base64, exact).\n"
        "Returns the file names.");
}

}  // namespace granmod::python
