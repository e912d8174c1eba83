// granmod probe: forward-backward strain increments on a packing (SPEC 5): modulus, zeta, chi.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/theory/errors.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::dem;

struct ProbeArguments {
  std::string file;
  std::string mode = "volume";
  std::string strain;
  std::string tolerance = "1e-4";
  std::string threads = "1";
  std::string max_steps = "2e6";
  bool central = false;
  bool linear = false;
  std::string format = "table";
};

int run_linear_response(const ProbeArguments& a, const std::string& format) {
  PackingData data;
  with_option(a.file, [&] { data = read_packing(a.file); });
  LinearResponseOptions options;
  // The probe's contact law: Mindlin springs and rotations unless the packing is frictionless.
  options.rotations = data.scene.contact.friction > 0;
  const auto start = std::chrono::steady_clock::now();
  LinearResponse r;
  with_option(a.file, [&] { r = linear_response(data.scene, options); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ordered_json tensor = ordered_json::array();
  for (const auto& row : r.stiffness) tensor.push_back(row);
  ordered_json out = {{"bulk", r.bulk}, {"shear", r.shear}, {"shear_12", r.shear_12}, {"stiffness_voigt", tensor},
                      {"voigt_order", "11 22 33 23 13 12, engineering shear strains, compression positive"},
                      {"degrees_of_freedom", r.degrees_of_freedom}, {"contacts_used", r.contacts_used},
                      {"rattlers_removed", r.rattlers}, {"floppy_modes", r.floppy_modes},
                      {"condition_estimate", r.condition_estimate}, {"solver", r.solver},
                      {"rotations", options.rotations}, {"seconds", seconds},
                      {"parameters", {{"file", a.file}, {"granmod_version", GRANMOD_VERSION}}}};
  if (format == "json") {
    std::cout << out.dump(2) << '\n';
    return 0;
  }
  std::cout << "linear response of " << a.file << " (" << r.degrees_of_freedom << " degrees of freedom, " << r.contacts_used
            << " contacts, " << r.rattlers << " rattlers removed, " << r.floppy_modes << " floppy modes, condition ~"
            << rounded(r.condition_estimate, 3) << ", " << rounded(seconds, 3) << " s)\n"
            << "  bulk " << rounded(r.bulk, 6) << " Pa, shear " << rounded(r.shear, 6) << " Pa (isotropic averages), "
            << "dsigma_12/dgamma_12 " << rounded(r.shear_12, 6) << " Pa\n  C (Pa, Voigt 11 22 33 23 13 12):\n";
  for (const auto& row : r.stiffness) {
    std::cout << "   ";
    for (double v : row) std::cout << ' ' << std::setw(12) << rounded(v, 5);
    std::cout << '\n';
  }
  return 0;
}

ordered_json matrix_json(const Mat3& m) {
  ordered_json rows = ordered_json::array();
  for (const auto& row : m.m) rows.push_back({row[0], row[1], row[2]});
  return rows;
}

ordered_json ratio_json(const stats::RatioMeasure& r) {
  return {{"mean_ratio", r.mean_ratio}, {"ratio_of_sums", r.ratio_of_sums}, {"used", r.used},
          {"left_out", r.left_out}, {"floor", r.floor}};
}

int run_probe_command(const ProbeArguments& a) {
  const std::string mode = parse_choice("--mode", a.mode, {"volume", "shear"});
  const std::string format = parse_choice("--format", a.format, {"table", "json"});
  if (a.linear) return run_linear_response(a, format);
  ProbeOptions options;
  options.mode = mode == "volume" ? ProbeMode::volume : ProbeMode::shear;
  if (!a.strain.empty()) {
    options.strain = parse_number("--strain", a.strain);
    if (*options.strain == 0 || std::abs(*options.strain) >= 0.1) {
      throw UsageError("--strain: must be non-zero with |E| < 0.1, got '" + a.strain + "'");
    }
  }
  options.unbalanced_tolerance = parse_in_open_interval("--tolerance", a.tolerance, 0.0, 1.0, "(0, 1)");
  options.threads = static_cast<int>(parse_whole_number("--threads", a.threads, 1, 1024));
  options.max_steps_per_stage = parse_whole_number("--max-steps", a.max_steps, 1, 1e15);
  options.central_difference = a.central;
  PackingData data;
  with_option(a.file, [&] { data = read_packing(a.file); });
  ProbeResult result;
  with_option(a.file, [&] { result = run_probe(data.scene, options); });
  const auto& z = result.irreversibility;
  const bool converged = result.forward.converged && result.backward.converged && (!result.reverse || result.reverse->converged);
  ordered_json out = {
      {"modulus", result.modulus},
      {"modulus_kind", result.mode == ProbeMode::volume ? "bulk (dsigma_kk/3)/de" : "shear dsigma_12/dgamma_12"},
      {"central_modulus", result.central_modulus ? ordered_json(*result.central_modulus) : ordered_json(nullptr)},
      {"mode", mode},
      {"strain", result.strain},
      {"stress", {{"R", matrix_json(result.reference.stress)}, {"F", matrix_json(result.forward.stress)},
                  {"B", matrix_json(result.backward.stress)}}},
      {"zeta", ratio_json(z.zeta)},
      {"chi", ratio_json(z.chi)},
      {"contacts", {{"reference", z.reference}, {"matched", z.matched}, {"left_out", z.zeta.left_out},
                    {"gained", z.gained}, {"lost", z.lost}}},
      {"steps", {{"F", result.forward.steps}, {"B", result.backward.steps},
                 {"reverse", result.reverse ? ordered_json(result.reverse->steps) : ordered_json(nullptr)}}},
      {"seconds", {{"F", result.forward.seconds}, {"B", result.backward.seconds},
                   {"reverse", result.reverse ? ordered_json(result.reverse->seconds) : ordered_json(nullptr)}}},
      {"converged", converged},
      {"reference", {{"pressure", result.reference_measurement.pressure},
                     {"Z", result.reference_measurement.coordination.z},
                     {"Z_star", result.reference_measurement.coordination.z_star},
                     {"phi", result.reference_measurement.solid_fraction}}},
      {"parameters", {{"file", a.file}, {"tolerance", options.unbalanced_tolerance}, {"threads", options.threads},
                      {"friction", result.friction_model}, {"central_difference", options.central_difference},
                      {"granmod_version", GRANMOD_VERSION}}}};
  if (format == "json") {
    std::cout << out.dump(2) << '\n';
  } else {
    std::cout << mode << " probe of " << a.file << ": strain " << rounded(result.strain, 4) << ", "
              << (result.mode == ProbeMode::volume ? "bulk" : "shear") << " modulus " << rounded(result.modulus, 6) << " Pa";
    if (result.central_modulus) std::cout << " (central difference " << rounded(*result.central_modulus, 6) << " Pa)";
    std::cout << "\n  zeta " << rounded(z.zeta.mean_ratio, 4) << " (ratio of sums " << rounded(z.zeta.ratio_of_sums, 4)
              << "), chi " << rounded(z.chi.mean_ratio, 4) << " (ratio of sums " << rounded(z.chi.ratio_of_sums, 4) << ")\n"
              << "  contacts: " << z.reference << " in R, " << z.zeta.left_out << " left out, " << z.gained << " gained, "
              << z.lost << " lost; steps F " << result.forward.steps << ", B " << result.backward.steps << "\n";
  }
  if (!converged) {
    std::cerr << "granmod probe: a relaxation did not reach the tolerance within --max-steps\n";
    return 1;
  }
  return 0;
}

}  // namespace

Command add_probe_command(CLI::App& parent) {
  auto a = std::make_shared<ProbeArguments>();
  CLI::App* app = parent.add_subcommand(
      "probe",
      "Strain probe of a packing (SPEC 5): from the file's state R, a homogeneous strain\n"
      "increment to the cell and every particle, relaxation at fixed cell (F), the opposite\n"
      "increment, relaxation again (B). Nothing slides: the probe uses Hertz-Mindlin without the\n"
      "Coulomb cap (infinite friction). Reports the modulus from R -> F (bulk (dsigma_kk/3)/de\n"
      "or shear dsigma_12/dgamma_12, Pa) and the irreversibility zeta (contact displacements)\n"
      "and chi (contact forces), as mean of ratios and ratio of sums.");
  app->add_option("FILE", a->file, "Packing file (granmod pack)")->required();
  app->add_option("--mode", a->mode, "volume (eps = (e/3) I) or shear (eps_12 = eps_21 = g/2)")->capture_default_str();
  app->add_option("--strain", a->strain,
                  "Compression-positive strain e or g; default: the size that changes the stress by "
                  "about 1 % of p, from the affine moduli");
  app->add_option("--tolerance", a->tolerance, "Relaxation: largest net force on the backbone / mean contact force")
      ->capture_default_str();
  app->add_option("--threads", a->threads, "OpenMP threads")->capture_default_str();
  app->add_option("--max-steps", a->max_steps, "Time steps allowed per relaxation")->capture_default_str();
  app->add_flag("--central", a->central, "Also relax -strain from R and report the central-difference modulus");
  app->add_flag("--linear", a->linear,
                "Instead of the nonlinear probe: the linear response of the contact network as it stands "
                "(6x6 elastic tensor, isotropic bulk and shear moduli, floppy modes, condition estimate)");
  app->add_option("--format", a->format, "table or json")->capture_default_str();
  return {app, [a] { return run_probe_command(*a); }};
}

}  // namespace granmod::cli
