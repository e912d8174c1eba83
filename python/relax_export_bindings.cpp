// granmod.relax and granmod.export_vtk: a Packing brought to static balance (what `import
// --relax` and `--p0` do), and a Packing as ParaView files (what `export-vtk` writes).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/measure.hpp"
#include "granmod/dem/prepare.hpp"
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
    dem::PreparationOptions bound;
    bound.material.elastic = scene.material.elastic;
    double diameter = 0.0;
    for (double r : scene.particles.radius) diameter += 2 * r / static_cast<double>(scene.particles.size());
    bound.sizes.mean_diameter = diameter;
    const double largest = dem::largest_preparation_pressure(bound);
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

}  // namespace

void bind_relax_and_export(py::module_& m) {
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
