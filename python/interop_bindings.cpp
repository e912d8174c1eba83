// granmod.import_packing: a packing another code wrote (LAMMPS data file or dump, a dump local
// of its contacts, an x y z r table, extended XYZ), as a Packing, the same reading `granmod
// import` does; export_xyz: a Packing as extended XYZ, as `granmod export-xyz` writes it.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/measure.hpp"
#include "granmod/interop/detect.hpp"
#include "granmod/interop/extxyz.hpp"
#include "granmod/interop/import.hpp"
#include "granmod/interop/lammps.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/workflows/make_packing.hpp"
#include "module_support.hpp"

namespace granmod::python {
namespace {

std::shared_ptr<Packing> import_packing(
    const py::object& path_object, double friction, const std::string& format,
    const std::optional<py::object>& contacts_object, const std::vector<std::string>& contact_columns,
    const std::optional<std::string>& units_name, const std::optional<long long>& timestep,
    const std::optional<std::vector<double>>& cell, const std::vector<double>& origin, double shear_modulus,
    double poisson, const std::optional<double>& density, const std::optional<double>& dump_diameter) {
  const std::string path = path_text(path_object);
  require_existing_path("path", path);
  try {
    interop::UnitsChoice units;
    if (units_name) units.given = interop::parse_lammps_units(*units_name, "units");
    if (origin.size() != 3) throw InvalidArgument("origin: 3 numbers");
    const interop::ImportedParticles imported = interop::read_particles(path, {interop::parse_particle_format(format),
                                                                               units,
                                                                               timestep,
                                                                               cell,
                                                                               {origin[0], origin[1], origin[2]},
                                                                               dump_diameter});
    double diameter = 0.0;
    for (double r : imported.particles.radius) diameter += 2 * r / static_cast<double>(imported.particles.size());
    interop::SceneChoices choices;
    choices.elastic = theory::Material(shear_modulus, poisson, diameter);
    choices.density = density;
    choices.friction = friction;
    auto packing = std::make_shared<Packing>();
    packing->source = path;
    packing->data.scene = with_name(path, [&] { return interop::scene_from(imported, choices); });
    nlohmann::ordered_json provenance = {{"command", "import_packing"},
                                         {"file", path},
                                         {"format", imported.format},
                                         {"units", imported.units},
                                         {"friction", friction}};
    if (contacts_object) {
      const std::string contacts_path = path_text(*contacts_object);
      const auto contacts =
          interop::read_lammps_contacts(contacts_path, contact_columns, units, timestep ? timestep : imported.timestep);
      const auto report = interop::set_springs(packing->data.scene, contacts);
      provenance["contacts"] = {{"file", contacts_path}, {"has_forces", contacts.has_forces}};
      provenance["contacts"].update(workflows::spring_report_json(report));
    }
    packing->data.provenance_json = provenance.dump();
    return packing;
  } catch (const InvalidArgument& error) {
    throw py::value_error(error.what());
  }
}

void export_xyz(const Packing& packing, const py::object& path_object) {
  const std::string path = writable_path("path", path_object);
  const dem::Scene scene = validated_copy(packing);
  const auto state = with_name(packing.name(), [&] { return dem::measure_scene(scene); });
  io::write_file_atomically(path, interop::extxyz_text(scene, state));
}

}  // namespace

void bind_import(py::module_& m) {
  m.def("export_xyz", &export_xyz, py::arg("packing"), py::arg("path"),
        "Writes a Packing as an extended XYZ frame (`granmod export-xyz`): Lattice (the cell vectors as\n"
        "rows), pbc, the material and friction as keys; species X, pos, radius, id, velo,\n"
        "angular_velocity, coordination per particle. ase.io.read and OVITO read it; import_packing\n"
        "reads it back (the springs are not in it).");
  m.def("import_packing", &import_packing, py::arg("path"), py::kw_only(), py::arg("friction"),
        py::arg("format") = "auto", py::arg("contacts") = py::none(),
        py::arg("contact_columns") = std::vector<std::string>{}, py::arg("units") = py::none(),
        py::arg("timestep") = py::none(), py::arg("cell") = py::none(),
        py::arg("origin") = std::vector<double>{0, 0, 0}, py::arg("shear_modulus") = 29e9, py::arg("poisson") = 0.2,
        py::arg("density") = py::none(), py::arg("diameter") = py::none(),
        "A packing another code wrote, as a Packing (what `granmod import` reads, without its relaxation):\n"
        "a LAMMPS data file (atom_style sphere) or dump custom snapshot (format 'lammps-data',\n"
        "'lammps-dump', or 'auto' from the first lines), extended XYZ ('extxyz': ASE, OVITO; its last\n"
        "frame), or an x y z r table ('table', with cell = 3 edge lengths or the 9 numbers a, b, c in m,\n"
        "and origin). contacts: a LAMMPS dump local of the contacts\n"
        "(patom1 patom2 [force p1 p2 p3], or name them with contact_columns); with forces each spring\n"
        "carries the tangential force it lists. units: the LAMMPS unit style (si, cgs, micro, nano; default\n"
        "what the file says, else si). friction (required) is the Coulomb mu_f of the run that made it;\n"
        "the material is the paper's glass unless given. diameter: every sphere's, for a dump without a\n"
        "radius column (in the file's length unit). The packing's provenance says what was read\n"
        "(p.provenance['contacts']). Raises ValueError naming the file, line and field.");
}

}  // namespace granmod::python
