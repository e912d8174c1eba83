// granmod import-probe: the strain probe that LAMMPS ran from an export-lammps --probe deck, read
// back: the states R, F and B from their dumps (the springs carrying LAMMPS's tangential
// forces), the modulus from their stresses and chi from their contact forces, as granmod's own
// probe computes them.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/interop/import.hpp"
#include "granmod/interop/lammps.hpp"
#include "granmod/io/file_set.hpp"
#include "granmod/stats/irreversibility.hpp"
#include "granmod/workflows/make_packing.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::dem;

struct ImportProbeArguments {
  std::string folder;
  std::string threads = "1";
  bool compare = false;
  std::string format = "table";
};

struct LammpsState {
  Scene scene;
  Mat3 stress;
  Measurement measurement;
  std::vector<stats::ContactState> contacts;  // centres only: LAMMPS's dumps have no rotations
  long long step = 0;
  double lammps_unbalanced = 0;
};

// probe.json as export-lammps writes it, each field checked: an edited or foreign file is
// refused naming the field, never read as 0 or NaN.
struct ProbeFile {
  std::string mode;
  double strain = 0;
  double tolerance = 1e-4;
  double shear_modulus = 0;
  double poisson = 0;
  double density = 0;
};

ProbeFile read_probe_file(const std::string& folder) {
  if (io::holds_incomplete_set(folder)) {
    throw UsageError(folder + ": holds " + io::incomplete_set_marker +
                     ": export-lammps was stopped while writing this deck; export it again");
  }
  const std::string path = folder + "/probe.json";
  const std::string text = read_input_file(path);
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& error) {
    throw UsageError(path + ": not JSON: " + error.what());
  }
  if (!document.is_object()) throw UsageError(path + ": not a probe file (a JSON object with mode, strain, ...)");
  auto number = [&](const char* name, double low, double high, bool open_low) {
    if (!document.contains(name) || !document[name].is_number()) {
      throw UsageError(path + ": '" + name + "' must be a number");
    }
    const double value = document[name].get<double>();
    if (!(std::isfinite(value) && (open_low ? value > low : value >= low) && value < high)) {
      throw UsageError(path + ": '" + name + "' is " + exact(value) + ", outside " + (open_low ? "(" : "[") +
                       exact(low) + ", " + exact(high) + ")");
    }
    return value;
  };
  ProbeFile probe;
  if (!document.contains("mode") || !document["mode"].is_string() ||
      (document["mode"] != "volume" && document["mode"] != "shear")) {
    throw UsageError(path + ": 'mode' must be \"volume\" or \"shear\"");
  }
  probe.mode = document["mode"].get<std::string>();
  probe.strain = number("strain", -0.1, 0.1, true);
  if (probe.strain == 0) throw UsageError(path + ": 'strain' is 0: a probe needs a strain");
  if (document.contains("tolerance")) probe.tolerance = number("tolerance", 0, 1, true);
  probe.shear_modulus = number("shear_modulus", 0, INFINITY, true);
  probe.poisson = number("poisson", -1, 0.5, true);
  probe.density = number("density", 0, INFINITY, true);
  return probe;
}

LammpsState read_state(const std::string& folder, const std::string& stage, const ProbeFile& probe) {
  LammpsState s;
  interop::ImportedParticles particles;
  interop::ImportedContacts contacts;
  as_input_error([&] {
    particles = interop::read_lammps_dump(folder + "/" + stage + "_atoms.dump");
    contacts = interop::read_lammps_contacts(folder + "/" + stage + "_contacts.dump");
  });
  interop::SceneChoices choices;
  double diameter = 0;
  for (double r : particles.particles.radius) diameter += 2 * r / static_cast<double>(particles.particles.size());
  with_option(folder + "/probe.json",
              [&] { choices.elastic = theory::Material(probe.shear_modulus, probe.poisson, diameter); });
  choices.density = probe.density;
  choices.friction = 100;  // springs kept; the engine below runs the probe's no-slip law
  as_input_error([&] {
    s.scene = interop::scene_from(particles, choices);
    interop::set_springs(s.scene, contacts);
  });
  const Engine<HertzMindlinNoSlip> engine(s.scene, {});
  s.stress = contact_stress(engine);
  s.measurement = measure(engine);
  const auto& id = engine.particles().id;
  for (const auto& c : dem::contacts(engine)) {
    // One orientation per pair (by id), so that the three states compare like with like.
    const bool flip = id[c.first] > id[c.second];
    const Vec3 l = flip ? -1.0 * c.branch : c.branch, f = flip ? -1.0 * c.force : c.force;
    s.contacts.push_back({static_cast<std::size_t>(std::min(id[c.first], id[c.second])),
                          static_cast<std::size_t>(std::max(id[c.first], id[c.second])),
                          {l.x, l.y, l.z},
                          {f.x, f.y, f.z}});
  }
  return s;
}

// The increment LAMMPS applied, from the cells: grad u = H_F H_R^-1 - I.
Mat3 applied_gradient(const Cell& from, const Cell& to) {
  return to.lattice() * from.inverse_lattice() + (-1.0) * Mat3::identity();
}

// Its strain (compression positive): volume -tr(grad u), shear -(du_x/dy + du_y/dx).
double applied_strain(const std::string& mode, const Mat3& gradient) {
  return mode == "volume" ? -gradient.trace() : -(gradient.m[0][1] + gradient.m[1][0]);
}

double modulus(const std::string& mode, const Mat3& from, const Mat3& to, double strain) {
  if (mode == "volume") return (to.trace() - from.trace()) / 3 / strain;
  // LAMMPS's xy is sum l_x f_y (granmod's m[1][0]); balanced states are symmetric to the tolerance.
  return 0.5 * ((to.m[0][1] + to.m[1][0]) - (from.m[0][1] + from.m[1][0])) / strain;
}

// LAMMPS's steps and imbalance at the end of each stage, where the deck's run wrote them
// (probe_stages.txt: "R|F|B step unbalanced" lines).
void read_stage_steps(const std::string& folder, LammpsState& r, LammpsState& f, LammpsState& b) {
  const std::string path = folder + "/probe_stages.txt";
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return;
  std::istringstream in(read_input_file(path));
  std::string stage;
  long long step;
  double unbalanced;
  while (in >> stage >> step >> unbalanced) {
    LammpsState* s = stage == "R" ? &r : stage == "F" ? &f : stage == "B" ? &b : nullptr;
    if (s) s->step = step, s->lammps_unbalanced = unbalanced;
  }
}

// granmod's own probe of the same R (LAMMPS's relaxed state, springs included), with the
// increment LAMMPS applied (its shear is simple: a rotation beside the symmetric shear, which
// changes the modulus by O(p / G)).
ProbeResult own_probe_of(const std::string& folder, const LammpsState& r, const std::string& mode, double strain,
                         const Mat3& gradient, int threads, double tolerance) {
  ProbeOptions options;
  options.mode = mode == "volume" ? ProbeMode::volume : ProbeMode::shear;
  options.strain = strain;
  options.gradient = gradient;
  options.threads = threads;
  options.unbalanced_tolerance = tolerance;
  std::optional<ProbeResult> own;
  with_option(folder, [&] { own = run_probe(r.scene, options); });
  return *own;
}

int run_import_probe(const ImportProbeArguments& a) {
  const std::string format = parse_choice("--format", a.format, {"table", "json"});
  const int threads = parse_thread_count("--threads", a.threads);
  const ProbeFile probe = read_probe_file(a.folder);
  const std::string& mode = probe.mode;
  const double strain = probe.strain;
  LammpsState r = read_state(a.folder, "R", probe), f = read_state(a.folder, "F", probe),
              b = read_state(a.folder, "B", probe);
  read_stage_steps(a.folder, r, f, b);
  stats::Irreversibility z;
  with_option(a.folder, [&] { z = stats::irreversibility(r.contacts, f.contacts, b.contacts); });
  const Mat3 gradient = applied_gradient(r.scene.cell, f.scene.cell);
  const double applied = applied_strain(mode, gradient);
  if (!(std::abs(applied - strain) <= 1e-6 * std::abs(strain))) {
    throw UsageError(a.folder + ": the boxes of R and F differ by a strain of " + exact(applied) +
                     ", probe.json says " + exact(strain) + ": are the dumps from this deck?");
  }
  const double lammps_modulus = modulus(mode, r.stress, f.stress, applied);
  ordered_json out = {
      {"folder", a.folder},
      {"mode", mode},
      {"strain", strain},
      {mode == "volume" ? "bulk" : "shear_12", lammps_modulus},
      {"modulus", lammps_modulus},
      {"modulus_kind", mode == "volume" ? "bulk (dsigma_kk/3)/de" : "shear dsigma_12/dgamma (simple shear)"},
      {"chi", {{"mean_ratio", z.chi.mean_ratio}, {"ratio_of_sums", z.chi.ratio_of_sums}}},
      {"zeta_centres",
       {{"mean_ratio", z.zeta.mean_ratio},
        {"ratio_of_sums", z.zeta.ratio_of_sums},
        {"note",
         "contact displacements from the centres only: LAMMPS's sphere dumps carry no "
         "accumulated rotations, so granmod's zeta (centres and rotations) is not available"}}},
      {"contacts", {{"reference", z.reference}, {"matched", z.matched}, {"lost", z.lost}, {"gained", z.gained}}},
      {"steps", {{"R", r.step}, {"F", f.step - r.step}, {"B", b.step - f.step}}},
      {"unbalanced_force_ratio",
       {{"R", r.measurement.unbalanced_force_ratio},
        {"F", f.measurement.unbalanced_force_ratio},
        {"B", b.measurement.unbalanced_force_ratio}}},
      {"R", workflows::measurement_json(r.measurement)}};
  std::optional<ProbeResult> own;
  if (a.compare) {
    own = own_probe_of(a.folder, r, mode, applied, gradient, threads, probe.tolerance);
    out["granmod_probe"] = {{mode == "volume" ? "bulk" : "shear_12", own->modulus},
                            {"modulus", own->modulus},
                            {"relative_difference", lammps_modulus / own->modulus - 1},
                            {"chi", own->irreversibility.chi.mean_ratio},
                            {"zeta", own->irreversibility.zeta.mean_ratio}};
  }
  if (format == "json") {
    std::cout << out.dump(2) << '\n';
  } else {
    std::cout << mode << " probe run by LAMMPS in " << a.folder << ": strain " << rounded(strain, 4) << ", "
              << (mode == "volume" ? "bulk modulus" : "shear_12 (C66)") << " " << rounded(lammps_modulus, 6) << " Pa\n"
              << "  chi " << rounded(z.chi.mean_ratio, 4) << " (ratio of sums " << rounded(z.chi.ratio_of_sums, 4)
              << "), zeta from the centres only " << rounded(z.zeta.mean_ratio, 4)
              << " (LAMMPS's dumps have no rotations)\n"
              << "  R: p = " << rounded(r.measurement.pressure, 6)
              << " Pa, Z* = " << rounded(r.measurement.coordination.z_star, 5) << "; contacts " << z.reference
              << " in R, " << z.lost << " lost, " << z.gained << " gained; LAMMPS steps R " << r.step << ", F "
              << f.step - r.step << ", B " << b.step - f.step << "; largest unbalanced force R "
              << rounded(r.measurement.unbalanced_force_ratio, 3) << ", F "
              << rounded(f.measurement.unbalanced_force_ratio, 3) << ", B "
              << rounded(b.measurement.unbalanced_force_ratio, 3) << "\n";
    if (own) {
      std::cout << "  granmod's probe of the same R: modulus " << rounded(own->modulus, 6)
                << " Pa (LAMMPS / granmod - 1 = " << rounded(lammps_modulus / own->modulus - 1, 3) << "), chi "
                << rounded(own->irreversibility.chi.mean_ratio, 4) << ", zeta "
                << rounded(own->irreversibility.zeta.mean_ratio, 4) << "\n";
    }
  }
  return 0;
}

}  // namespace

Command import_probe_command() {
  auto a = std::make_shared<ImportProbeArguments>();
  Command command("import-probe",
                  "Read back the strain probe LAMMPS ran from `granmod export-lammps FILE --probe volume|shear`\n"
                  "(its folder: probe.json and the dumps R_, F_, B_atoms.dump and _contacts.dump): the modulus\n"
                  "from the three states' stresses and chi from their contact forces, computed as granmod's\n"
                  "probe computes them, with the springs carrying LAMMPS's tangential forces. zeta needs each\n"
                  "sphere's rotation, which LAMMPS's dumps do not carry: it is given from the centres only.");
  command.option("FOLDER", a->folder, "The folder export-lammps --probe wrote and LAMMPS ran in").required();
  command.flag("--compare", a->compare, "Also run granmod's own probe on LAMMPS's state R, same strain, and compare");
  command.option("--threads", a->threads, "OpenMP threads for --compare").show_default();
  command.option("--format", a->format, "table or json").show_default();
  command.run = [a] { return run_import_probe(*a); };
  return command;
}

}  // namespace granmod::cli
