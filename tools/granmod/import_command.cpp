// granmod import: a packing from another code's files (LAMMPS data file or dump, LAMMPS dump
// local of its contacts, a plain x y z r table) as a granmod packing file, measured under
// granmod's law, and brought to static balance when asked.
#include <unistd.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/preparation_options.hpp"
#include "granmod/interop/detect.hpp"
#include "granmod/interop/import.hpp"
#include "granmod/interop/lammps.hpp"
#include "granmod/interop/text_table.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/workflows/make_packing.hpp"
#include "granmod/workflows/relax_imported.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::dem;
using namespace granmod::interop;

struct ImportArguments {
  std::string file;
  std::string out;
  std::string from = "auto";
  std::string contacts;
  std::string contact_columns;
  std::string units;
  std::string timestep;
  std::string cell;
  std::string origin = "0,0,0";
  std::string diameter;  // a dump without radii: every sphere's
  std::string shear_modulus = "29e9";
  std::string poisson = "0.2";
  std::string density;
  std::string friction;
  bool relax = false;
  std::string pressure;
  std::string tolerance = "1e-4";
  std::string max_steps = "1e6";
  std::string threads = "1";
  std::string format = "table";
};

std::vector<std::string> names(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (std::size_t k = 0; k <= text.size(); ++k) {
    if (k == text.size() || text[k] == ',') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else if (text[k] != ' ') {
      item.push_back(text[k]);
    }
  }
  return out;
}

// The command's options checked against the format, then the library's reading.
ImportedParticles read_particles(const ImportArguments& a, ParticleFormat format, UnitsChoice units,
                                 std::optional<long long> timestep) {
  ReadRequest request{format, units, timestep, std::nullopt, {}, std::nullopt};
  if (!a.diameter.empty()) request.diameter = parse_number("--diameter", a.diameter);
  if (format == ParticleFormat::table) {
    if (a.cell.empty())
      throw UsageError("--cell: required for a text table (LX,LY,LZ or the 9 numbers ax,ay,az,bx,...)");
    request.cell = parse_value_list("--cell", a.cell);
    const auto o = parse_value_list("--origin", a.origin);
    if (o.size() != 3) throw UsageError("--origin: 3 numbers, got " + std::to_string(o.size()));
    request.origin = {o[0], o[1], o[2]};
    with_option("--cell", [&] { lattice_from_numbers(*request.cell); });
  } else if (!a.cell.empty()) {
    throw UsageError("--cell: only for a text table (LAMMPS files carry their box)");
  } else if (format == ParticleFormat::lammps_data && timestep) {
    throw UsageError("--timestep: a data file has one state; the option is for dumps");
  } else if (format == ParticleFormat::extxyz && timestep) {
    throw UsageError("--timestep: for LAMMPS dumps; an extended XYZ file's last frame is read");
  }
  ImportedParticles imported;
  as_input_error([&] { imported = interop::read_particles(a.file, request); });
  return imported;
}

// What setting springs from a contact dump found (spring_report_json), for people.
void print_contacts(const ordered_json& c, std::size_t found) {
  std::cout << "  contacts from " << c["file"].get<std::string>() << ": " << c["entries"].get<std::size_t>()
            << " rows, " << c["touching"].get<std::size_t>() << " touching here ("
            << c["not_touching"].get<std::size_t>() << " not, " << c["duplicates"].get<std::size_t>()
            << " listed twice); granmod finds " << found << "; " << c["springs"].get<std::size_t>()
            << " tangential springs set";
  if (c["springs"].get<std::size_t>() > 0) {
    std::cout << " (" << c["beyond_coulomb"].get<std::size_t>() << " above mu_f P)";
  }
  if (c["has_forces"].get<bool>()) {
    std::cout << "; normal forces differ from granmod's Hertz law by at most "
              << rounded(c["largest_normal_force_difference"].get<double>(), 3) << " of the mean";
  }
  std::cout << "\n";
}

// One state's line of the table: phi, Z, Z*, rattlers, p, q/p and the balance.
void print_state(const char* label, const Measurement& m) {
  std::cout << "  " << label << ": phi = " << rounded(m.solid_fraction, 6) << ", Z = " << rounded(m.coordination.z, 5)
            << ", Z* = " << rounded(m.coordination.z_star, 5) << ", rattlers "
            << rounded(m.coordination.rattler_fraction, 4) << ", p = " << rounded(m.pressure, 6)
            << " Pa, q/p = " << rounded(m.deviatoric_over_p, 3) << ", largest unbalanced force "
            << rounded(m.unbalanced_force_ratio, 3) << " of the mean contact force (torque "
            << rounded(m.unbalanced_torque_ratio, 3) << ")\n";
}

// The relaxation's line: its kind, steps, seconds and how far it moved the spheres (mean diameter d).
void print_relaxation(const workflows::Relaxation& r, double d) {
  std::cout << "  relaxed (" << r.kind << "): " << r.steps << " steps, " << rounded(r.wall_seconds, 3) << " s, "
            << (r.converged ? "balanced" : "NOT balanced within --max-steps") << "; moved at most "
            << rounded(r.largest_displacement / d, 3) << " d (rms " << rounded(r.rms_displacement / d, 3)
            << " d) besides the cell's change, volume x " << rounded(r.volume_ratio, 6) << "\n";
}

// Measured as read, relaxed if asked (workflows::relax_imported), written, reported.
int import_scene(const ImportArguments& a, const Scene& scene, const ordered_json& source,
                 const workflows::RelaxRequest& request, const std::string& format) {
  const workflows::RelaxedImport result = workflows::relax_imported(scene, request);
  ordered_json out = source;
  out["contact_law"] = to_string(result.law);
  out["as_read"] = workflows::measurement_json(result.as_read);
  out["as_read"]["balanced"] = result.balanced_as_read;
  if (result.relaxation) {
    out["relaxation"] = workflows::to_json(*result.relaxation);
    out["relaxed"] = workflows::measurement_json(*result.relaxed);
  }
  try {
    write_packing(a.out, result.state, ordered_json{{"command", "import"}, {"result", out}}.dump());
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--out: ") + error.what());
  }
  if (format == "json") {
    std::cout << out.dump(2) << '\n';
  } else {
    std::cout << "imported " << scene.particles.size() << " spheres from " << a.file << " ("
              << source["format"].get<std::string>() << ", units " << source["units"].get<std::string>() << "), law "
              << to_string(result.law) << "\n";
    if (source.contains("contacts")) print_contacts(source["contacts"], result.as_read.contacts);
    print_state("as read", result.as_read);
    const std::string balance = " under granmod's law (tolerance " + exact(request.tolerance) + ")";
    if (!result.balanced_as_read) {
      std::cout << "  NOT in static balance" << balance
                << (result.relaxation ? "" : ": --relax brings it to balance at this cell, --p0 P to a pressure P")
                << "\n";
    } else {
      std::cout << "  in static balance" << balance << "\n";
    }
    if (result.relaxation) {
      print_relaxation(*result.relaxation, scene.material.elastic.diameter());
      print_state("relaxed", *result.relaxed);
    }
    std::cout << "written to " << a.out << "\n";
  }
  if (result.relaxation && !result.relaxation->converged) {
    std::cerr << "granmod import: the relaxation did not balance within --max-steps; the state reached is in " << a.out
              << '\n';
    return 1;
  }
  return 0;
}

// pack's bound on p0 for these spheres: above it the mean overlap nears the engine's blow-up limit.
void require_pressure_within_bound(double pressure, const theory::Material& elastic) {
  const double largest = workflows::largest_relaxation_pressure(elastic);
  if (pressure > largest) {
    throw UsageError("--p0: " + exact(pressure) + " Pa is above " + exact(largest) +
                     " Pa, the most these spheres' Hertz contacts take (pack's bound for them)");
  }
}

// --contacts: the dump local's springs set on the scene; what was read and set, for the report.
ordered_json add_contact_springs(const ImportArguments& a, Scene& scene, const UnitsChoice& units,
                                 std::optional<long long> timestep) {
  ImportedContacts contacts;
  as_input_error([&] {
    contacts = read_lammps_contacts(a.contacts, names(a.contact_columns), {units.given ? units.given : std::nullopt},
                                    timestep);
  });
  SpringReport report;
  as_input_error([&] { report = set_springs(scene, contacts); });
  ordered_json used = ordered_json::array();
  for (const auto& c : contacts.columns) used.push_back(c);
  ordered_json described = {{"file", a.contacts}, {"columns", used}, {"has_forces", contacts.has_forces}};
  described.update(workflows::spring_report_json(report));
  return described;
}

int run_import(const ImportArguments& a) {
  const std::string from = parse_choice("--from", a.from, {"auto", "lammps-data", "lammps-dump", "table", "extxyz"});
  const std::string format = parse_choice("--format", a.format, {"table", "json"});
  if (a.out.empty()) throw UsageError("--out: required (the packing file to write)");
  if (a.friction.empty()) {
    throw UsageError(
        "--friction: required (the Coulomb coefficient mu_f of the simulation that made the packing, "
        ">= 0; 0 for frictionless)");
  }
  SceneChoices choices;
  const double mu = parse_number("--shear-modulus", a.shear_modulus);
  const double nu = parse_number("--poisson", a.poisson);
  with_option("--shear-modulus", [&] { theory::Material(mu, 0.2, 1.0); });
  with_option("--poisson", [&] { theory::Material(1.0, nu, 1.0); });
  choices.friction = parse_number("--friction", a.friction);
  with_option("--friction", [&] {
    ContactParameters c;
    c.friction = choices.friction;
    validate_contact_parameters(c);
  });
  if (!a.density.empty()) {
    choices.density = parse_number("--density", a.density);
    if (!(*choices.density > 0)) throw UsageError("--density: must be > 0 kg/m^3, got '" + a.density + "'");
  }
  UnitsChoice units;
  if (!a.units.empty()) as_input_error([&] { units.given = parse_lammps_units(a.units, "--units"); });
  std::optional<long long> timestep;
  if (!a.timestep.empty()) timestep = static_cast<long long>(parse_whole_number("--timestep", a.timestep, 0, 9e15));
  const double tolerance = parse_in_open_interval("--tolerance", a.tolerance, 0.0, 1.0, "(0, 1)");
  const std::uint64_t max_steps = parse_whole_number("--max-steps", a.max_steps, 1, 1e12);
  const int threads = parse_thread_count("--threads", a.threads);
  std::optional<double> pressure;
  if (!a.pressure.empty()) {
    pressure = parse_number("--p0", a.pressure);
    if (!(*pressure > 0)) throw UsageError("--p0: must be > 0 Pa, got '" + a.pressure + "'");
    if (a.relax) throw UsageError("--relax: not with --p0, which relaxes the state under that pressure");
  }
  if (!a.contact_columns.empty() && a.contacts.empty()) throw UsageError("--contact-columns: only with --contacts");
  io::require_writable_file("--out", a.out);

  std::optional<ParticleFormat> file_format = parse_particle_format(from);
  if (!file_format) as_input_error([&] { file_format = detect_format(a.file); });
  const ImportedParticles imported = read_particles(a, *file_format, units, timestep);
  double diameter_sum = 0.0;
  for (double r : imported.particles.radius) diameter_sum += 2 * r;
  choices.elastic = theory::Material(mu, nu, diameter_sum / static_cast<double>(imported.particles.size()));
  if (pressure) require_pressure_within_bound(*pressure, choices.elastic);
  Scene scene;
  with_option(a.file, [&] { scene = scene_from(imported, choices); });
  ordered_json source = {{"file", a.file},
                         {"format", imported.format},
                         {"units", imported.units},
                         {"timestep", imported.timestep ? ordered_json(*imported.timestep) : ordered_json(nullptr)},
                         {"atom_types", imported.atom_types},
                         {"velocities", imported.has_velocities},
                         {"angular_velocities", imported.has_angular_velocities},
                         {"shear_modulus", mu},
                         {"poisson", nu},
                         {"density", scene.material.density},
                         {"friction", choices.friction}};
  if (!a.contacts.empty()) {
    // A dump local of the same run: its snapshot at the particles' timestep where they have one.
    source["contacts"] = add_contact_springs(a, scene, units, timestep ? timestep : imported.timestep);
  }
  return import_scene(a, scene, source, {a.relax, pressure, tolerance, max_steps, threads}, format);
}

}  // namespace

Command import_command() {
  auto a = std::make_shared<ImportArguments>();
  Command command("import",
                  "Read a packing another code wrote and write it as a granmod packing file: a LAMMPS (or\n"
                  "LIGGGHTS) data file of atom_style sphere, a LAMMPS dump custom snapshot (id, x y z or xs ys zs\n"
                  "or xu yu zu, radius or diameter; vx vy vz, omegax omegay omegaz and mass where present), or a\n"
                  "plain x y z r table (YADE's export.text) with --cell. With --contacts, a LAMMPS dump local of\n"
                  "the contacts (compute property/local patom1 patom2 and compute pair/local force p1 p2 p3, both\n"
                  "with cutoff radius):\n"
                  "each contact's tangential spring is set to carry the force it lists. Reports phi, Z, Z*,\n"
                  "rattlers, p, q/p and the largest unbalanced force under granmod's Hertz-Mindlin law, and with\n"
                  "--relax (fixed cell) or --p0 (stress-controlled) brings the state to static balance first.");
  command.option("FILE", a->file, "The packing to read").required();
  command.option("--out", a->out, "Packing file to write (required)");
  command.option("--from", a->from, "auto, lammps-data, lammps-dump, table or extxyz (extended XYZ: ASE, OVITO)")
      .show_default();
  command.option("--contacts", a->contacts,
                 "A LAMMPS dump local of the contacts (its last snapshot, or the one at the particles' timestep)");
  command.option("--contact-columns", a->contact_columns,
                 "The dump local's columns for patom1,patom2[,force,p1,p2,p3]; default by position (after an\n"
                 "index column): 2 columns are the ids, 6 the ids then force p1 p2 p3");
  command.option("--units", a->units,
                 "LAMMPS unit style of the numbers: si, cgs, micro or nano; default what the file says, else si");
  command.option("--timestep", a->timestep, "The dump's snapshot at this timestep; default its last");
  command.option("--diameter", a->diameter,
                 "For a LAMMPS dump without a radius or diameter column (dump atom, or custom without one), or an "
                 "extended XYZ file without radius: every sphere's diameter, in m or the --units' length");
  command.option("--cell", a->cell, "For a table: the periodic cell, LX,LY,LZ or ax,ay,az,bx,by,bz,cx,cy,cz (m)");
  command.option("--origin", a->origin, "For a table: the cell's corner (m)").show_default();
  command.option("--shear-modulus", a->shear_modulus, "Grains' shear modulus mu in Pa (the paper's glass)")
      .show_default();
  command.option("--poisson", a->poisson, "Grains' Poisson ratio nu, in (-1, 0.5)").show_default();
  command.option("--density", a->density, "Grain density in kg/m^3; default the file's, else 2500");
  command.option("--friction", a->friction, "Coulomb friction mu_f of the packing's contacts, in [0, 100] (required)");
  command.flag("--relax", a->relax, "Relax to static balance at the file's cell (FIRE) before writing");
  command.option("--p0", a->pressure,
                 "Relax to static balance under this isotropic pressure in Pa, the cell moving too "
                 "(frictionless: the enthalpy minimised, as pack does; with friction FIRE)");
  command
      .option("--tolerance", a->tolerance,
              "Balance: largest net force (and torque / R) on a backbone particle over the mean contact force")
      .show_default();
  command.option("--max-steps", a->max_steps, "Relaxation steps allowed").show_default();
  command.option("--threads", a->threads, "OpenMP threads").show_default();
  command.option("--format", a->format, "table or json (one object on stdout)").show_default();
  command.run = [a] { return run_import(*a); };
  return command;
}

}  // namespace granmod::cli
