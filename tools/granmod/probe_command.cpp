// granmod probe: forward-backward strain increments on a packing (SPEC 5): modulus, zeta, chi.
#include <unistd.h>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/ladder.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/interop/vtk.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/file_set.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/workflows/modes_analysis.hpp"
#include "granmod/workflows/probe_reports.hpp"
#include "granmod/workflows/refit_file.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::dem;

struct ProbeArguments {
  std::string scene_file;  // --scene or --config, for the provenance
  std::string file;
  std::string mode = "volume";
  std::string law = "no-slip";
  std::string strain;
  std::string tolerance = exact(ProbeOptions{}.unbalanced_tolerance);
  std::string threads = "1";
  std::string max_steps = "2e6";
  bool central = false;
  bool linear = false;
  bool tangential_turning = false;
  bool ladder = false;
  bool modes = false;    // with --ladder: the kinematic counts too
  std::string brackets;  // a refit file, for the ladder's theory_refit rung
  bool quiet = false;
  bool progress = false;
  std::string solver = "auto";
  std::string format = "table";
  std::string vtk;
  std::string contact_ratios;  // a CSV file of each contact's zeta and chi
};

LinearResponseOptions linear_options(const ProbeArguments& a) {
  LinearResponseOptions options;
  const std::string solver = parse_choice("--solver", a.solver, {"auto", "cholmod-minres", "ldlt", "cg"});
  options.solver = solver == "ldlt"             ? LinearSolver::ldlt
                   : solver == "cg"             ? LinearSolver::conjugate_gradient
                   : solver == "cholmod-minres" ? LinearSolver::cholmod_minres
                                                : LinearSolver::automatic;
  options.threads = parse_thread_count("--threads", a.threads);
  options.rotations = parse_choice("--law", a.law, {"no-slip", "frictionless"}) == "no-slip";
  options.tangential_turning = a.tangential_turning;
  if (a.tangential_turning && !options.rotations)
    throw UsageError("--tangential-turning: a frictionless probe has no tangential forces to turn");
  if (a.tangential_turning &&
      (options.solver == LinearSolver::ldlt || options.solver == LinearSolver::conjugate_gradient))
    throw UsageError("--tangential-turning: K is then not symmetric; only --solver cholmod-minres (or auto) takes it");
  return options;
}

// A strain the state cannot measure with is the --strain option's fault (or the default's).
template <class Run>
auto strain_named(const Run& run, const std::string& file) {
  try {
    return run();
  } catch (const StrainOutOfRange& error) {
    throw UsageError("--strain: " + std::string(error.what()) + " (" + file + ")");
  }
}

// The scene file the options came from, in the document's parameters (when there was one).
void with_scene_file(ordered_json& parameters, const ProbeArguments& a) {
  if (!a.scene_file.empty()) parameters["scene_file"] = a.scene_file;
}

void print_tensor(const ElasticTensor& t) {
  std::cout << "  bulk " << rounded(t.bulk, 6) << " Pa, shear_iso " << rounded(t.shear, 6)
            << " Pa (isotropic averages), shear_12 (C66, dsigma_12/dgamma_12) " << rounded(t.shear_12, 6)
            << " Pa\n  C (Pa, Voigt 11 22 33 23 13 12):\n";
  for (const auto& row : t.stiffness) {
    std::cout << "   ";
    for (double v : row) std::cout << ' ' << std::setw(12) << rounded(v, 5);
    std::cout << '\n';
  }
}

// Exit status 1 with one line when a relaxation ran out of steps (the results are still printed).
int report_unconverged() {
  std::cerr << "granmod probe: a relaxation did not reach the tolerance within --max-steps\n";
  return 1;
}

int run_linear_response(const ProbeArguments& a, const std::string& format) {
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  // The probe's contact law (SPEC 5: nothing slides): Mindlin springs and rotations, whatever
  // friction made the packing.
  const LinearResponseOptions options = linear_options(a);
  const auto start = std::chrono::steady_clock::now();
  LinearResponse r;
  with_option(a.file, [&] { r = linear_response(data.scene, options); });
  const double seconds = seconds_since(start);
  ordered_json out = workflows::linear_response_json(r);
  out["rotations"] = options.rotations;
  out["tangential_turning"] = options.tangential_turning;
  out["seconds"] = seconds;
  out["parameters"] = {{"file", a.file},
                       {"law", options.rotations ? "no-slip" : "frictionless"},
                       {"threads", options.threads},
                       {"granmod_version", GRANMOD_VERSION}};
  with_scene_file(out["parameters"], a);
  if (format == "json") {
    std::cout << out.dump(2) << '\n';
    for (const auto& w : r.warnings) std::cerr << "granmod probe: warning: " << w << '\n';
    return 0;
  }
  std::cout << "linear response of " << a.file << " (" << r.degrees_of_freedom << " degrees of freedom, "
            << r.contacts_used << " contacts, " << r.rattlers << " rattlers removed; " << r.solver << ")\n  ";
  if (r.floppy_modes) std::cout << *r.floppy_modes << " floppy modes, ";
  if (r.negative_modes) std::cout << *r.negative_modes << " negative modes, ";
  if (r.negative_modes_excited) std::cout << *r.negative_modes_excited << " negative modes excited by the loads, ";
  if (r.iterations) std::cout << *r.iterations << " iterations, ";
  if (r.factor_nonzeros) std::cout << "factor non-zeros " << rounded(*r.factor_nonzeros, 3) << ", ";
  if (r.lu_nonzeros) std::cout << "LU non-zeros " << rounded(*r.lu_nonzeros, 3) << ", ";
  std::cout << "residual " << rounded(r.residual, 2) << ", " << rounded(seconds, 3) << " s (assemble "
            << rounded(r.stages.assemble, 3) << ", order " << rounded(r.stages.order, 3) << ", factor "
            << rounded(r.stages.factor, 3) << ", solve " << rounded(r.stages.solve, 3) << "), peak memory "
            << rounded(r.peak_memory_bytes / 1e6, 4) << " MB\n";
  for (const auto& w : r.warnings) std::cout << "warning: " << w << '\n';
  print_tensor(r.elastic);
  return 0;
}

ProbeOptions probe_options(const ProbeArguments& a, const std::string& mode) {
  ProbeOptions options;
  options.mode = mode == "shear" ? ProbeMode::shear : ProbeMode::volume;
  options.law = parse_choice("--law", a.law, {"no-slip", "frictionless"}) == "no-slip" ? ProbeLaw::no_slip
                                                                                       : ProbeLaw::frictionless;
  if (!a.strain.empty()) {
    options.strain = parse_number("--strain", a.strain);
    if (*options.strain == 0 || std::abs(*options.strain) >= 0.1) {
      throw UsageError("--strain: must be non-zero with |E| < 0.1, got '" + a.strain + "'");
    }
  }
  options.unbalanced_tolerance = parse_in_open_interval("--tolerance", a.tolerance, 0.0, 1.0, "(0, 1)");
  options.threads = parse_thread_count("--threads", a.threads);
  options.max_steps_per_stage = parse_whole_number("--max-steps", a.max_steps, 1, 1e15);
  options.central_difference = a.central;
  return options;
}

int run_tensor_probe_command(const ProbeArguments& a, const std::string& format) {
  const ProbeOptions options = probe_options(a, "tensor");
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  TensorProbeResult t;
  with_option(a.file, [&] { t = strain_named([&] { return run_tensor_probe(data.scene, options); }, a.file); });
  if (format == "json") {
    ordered_json out = workflows::tensor_probe_json(t);
    out["mode"] = "tensor";
    out["parameters"] = {{"file", a.file},
                         {"law", to_string(options.law)},
                         {"tolerance", options.unbalanced_tolerance},
                         {"threads", options.threads},
                         {"central_difference", options.central_difference},
                         {"granmod_version", GRANMOD_VERSION}};
    with_scene_file(out["parameters"], a);
    std::cout << out.dump(2) << '\n';
  } else {
    std::cout << "six-component probe of " << a.file << " (" << rounded(t.seconds, 3) << " s, strains";
    for (double e : t.strain) std::cout << ' ' << rounded(e, 3);
    std::cout << ")\n";
    print_tensor(t.elastic);
  }
  if (!t.converged) {
    return report_unconverged();
  }
  return 0;
}

int run_ladder_command(const ProbeArguments& a, const std::string& format) {
  LadderOptions options;
  options.probe = probe_options(a, "tensor");
  options.linear = linear_options(a);
  if (!a.brackets.empty()) options.refit = workflows::read_refit_file("--brackets", a.brackets);
  if (!a.quiet && (a.progress || isatty(STDERR_FILENO))) {
    options.on_rung = [](LadderModel model) { std::cerr << "ladder: " << to_string(model) << "...\n"; };
  }
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  Ladder ladder;
  with_option(a.file, [&] { ladder = run_ladder(data.scene, options); });
  ordered_json kinematics;
  if (a.modes)
    with_option(a.file, [&] { kinematics = workflows::kinematic_columns(data.scene, options.probe.threads); });
  const auto& m = ladder.theory.measurement;
  const auto& lr = ladder.linear;
  if (format == "json") {
    ordered_json out = workflows::ladder_json(ladder, data.scene.particles.size());
    out["parameters"] = {{"file", a.file},
                         {"law", to_string(options.probe.law)},
                         {"tolerance", options.probe.unbalanced_tolerance},
                         {"threads", options.probe.threads},
                         {"granmod_version", GRANMOD_VERSION}};
    with_scene_file(out["parameters"], a);
    if (a.modes) out["kinematics"] = kinematics;
    std::cout << out.dump(2) << '\n';
  } else {
    std::cout << "ladder of models for " << a.file << ": N " << data.scene.particles.size() << ", p "
              << rounded(m.pressure, 4) << " Pa, phi " << rounded(m.solid_fraction, 4) << ", Z* "
              << rounded(m.coordination.z_star, 4) << ", rattlers " << rounded(m.coordination.rattler_fraction, 3)
              << "; fitted forces: "
              << (ladder.theory.fitted_family ? stats::to_string(*ladder.theory.fitted_family) : "none") << "\n";
    Table table({"model", "bulk_MPa", "shear_iso_MPa", "seconds", "bulk_error", "shear_iso_error"});
    for (const auto& r : ladder.rungs) {
      table.add_row({to_string(r.model), rounded(r.bulk / 1e6, 5), rounded(r.shear / 1e6, 5), rounded(r.seconds, 3),
                     rounded(r.bulk_error, 3), rounded(r.shear_error, 3)});
    }
    table.write_aligned(std::cout);
    for (const auto& w : ladder.theory.warnings) std::cout << "warning: " << w << '\n';
    for (const auto& w : lr.warnings) std::cout << "warning: linear_response: " << w << '\n';
    for (const auto& r : ladder.rungs)
      if (!r.failure.empty()) std::cout << to_string(r.model) << ": " << r.failure << '\n';
    if (a.modes) {
      std::cout << "kinematics (granmod modes, no-slip):";
      for (const auto& [name, value] : kinematics.items()) std::cout << ' ' << name << ' ' << value.dump();
      std::cout << '\n';
    }
  }
  if (!ladder.nonlinear.converged) {
    return report_unconverged();
  }
  return 0;
}

// R, F and B as ParaView files, F and B with each particle's displacement from R and its
// non-affine part; returns the collection's path.
std::string write_probe_vtk(const std::string& folder, const std::string& file, const ProbeStates& states) {
  const std::string stem = std::filesystem::path(file).stem().string();
  const auto forward = interop::displacements(states.reference.scene, states.forward.scene);
  const auto backward = interop::displacements(states.reference.scene, states.backward.scene);
  std::vector<std::vector<std::string>> steps;
  try {
    io::FileSet set(folder);
    steps.push_back(interop::add_vtk_state(set, {stem + "_R", &states.reference, {}, {}, {}}));
    steps.push_back(interop::add_vtk_state(set, {stem + "_F", &states.forward, forward.total, forward.non_affine, {}}));
    steps.push_back(
        interop::add_vtk_state(set, {stem + "_B", &states.backward, backward.total, backward.non_affine, {}}));
    interop::add_vtk_collection(set, stem + "_probe.pvd", steps);
    set.commit();
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--vtk: ") + error.what());
  }
  return folder + "/" + stem + "_probe.pvd";
}

int run_probe_command(const ProbeArguments& a) {
  const std::string mode = parse_choice("--mode", a.mode, {"volume", "shear", "tensor"});
  const std::string format = parse_choice("--format", a.format, {"table", "json"});
  if (a.linear && a.ladder) throw UsageError("--linear and --ladder: choose one");
  if (a.tangential_turning && !a.linear)
    throw UsageError("--tangential-turning: a term of the linear response; give --linear");
  if (!a.brackets.empty() && !a.ladder)
    throw UsageError("--brackets: adds the ladder's theory_refit rung; give --ladder");
  if (a.modes && !a.ladder)
    throw UsageError("--modes: adds the kinematic counts to the ladder's report; give --ladder");
  if (!a.vtk.empty() && (a.linear || a.ladder || mode == "tensor")) {
    throw UsageError("--vtk: the states R, F and B of a volume or shear probe (not with --linear, --ladder or tensor)");
  }
  if (!a.vtk.empty()) io::require_writable_folder("--vtk", a.vtk);
  if (!a.contact_ratios.empty() && (a.linear || a.ladder || mode == "tensor"))
    throw UsageError(
        "--contact-ratios: the contacts of a volume or shear probe (not with --linear, --ladder or tensor)");
  if (!a.contact_ratios.empty()) io::require_writable_file("--contact-ratios", a.contact_ratios);
  if (a.linear) return run_linear_response(a, format);
  if (a.ladder) return run_ladder_command(a, format);
  if (mode == "tensor") return run_tensor_probe_command(a, format);
  ProbeOptions options = probe_options(a, mode);
  options.keep_states = !a.vtk.empty();
  options.per_contact = !a.contact_ratios.empty();
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  ProbeResult result;
  with_option(a.file, [&] { result = strain_named([&] { return run_probe(data.scene, options); }, a.file); });
  const auto& z = result.irreversibility;
  const bool converged =
      result.forward.converged && result.backward.converged && (!result.reverse || result.reverse->converged);
  ordered_json out = workflows::probe_json(result);
  out["parameters"] = {{"file", a.file},
                       {"law", to_string(options.law)},
                       {"tolerance", options.unbalanced_tolerance},
                       {"threads", options.threads},
                       {"friction", result.friction_model},
                       {"central_difference", options.central_difference},
                       {"granmod_version", GRANMOD_VERSION}};
  with_scene_file(out["parameters"], a);
  if (result.states) out["vtk"] = write_probe_vtk(a.vtk, a.file, *result.states);
  if (options.per_contact) {
    io::write_file_atomically(a.contact_ratios, workflows::contact_ratios_csv(z));
    out["contact_ratios"] = a.contact_ratios;
  }
  if (format == "json") {
    std::cout << out.dump(2) << '\n';
  } else {
    std::cout << mode << " probe of " << a.file << ": strain " << rounded(result.strain, 4) << ", "
              << (result.mode == ProbeMode::volume ? "bulk modulus" : "shear_12 (C66)") << " "
              << rounded(result.modulus, 6) << " Pa";
    if (result.central_modulus) std::cout << " (central difference " << rounded(*result.central_modulus, 6) << " Pa)";
    std::cout << "\n  zeta " << rounded(z.zeta.mean_ratio, 4) << " (ratio of sums " << rounded(z.zeta.ratio_of_sums, 4)
              << "), chi " << rounded(z.chi.mean_ratio, 4) << " (ratio of sums " << rounded(z.chi.ratio_of_sums, 4)
              << ")\n"
              << "  contacts: " << z.reference << " in R, " << z.zeta.left_out << " left out, " << z.gained
              << " gained, " << z.lost << " lost; steps F " << result.forward.steps << ", B " << result.backward.steps
              << "\n";
    if (result.states) std::cout << "  ParaView: " << out["vtk"].get<std::string>() << " (R, F, B)\n";
  }
  if (!converged) {
    return report_unconverged();
  }
  return 0;
}

}  // namespace

Command probe_command() {
  auto a = std::make_shared<ProbeArguments>();
  Command command("probe",
                  "Strain probe of a packing (SPEC 5): from the file's state R, a homogeneous strain\n"
                  "increment to the cell and every particle, relaxation at fixed cell (F), the opposite\n"
                  "increment, relaxation again (B). Nothing slides: the probe uses Hertz-Mindlin without the\n"
                  "Coulomb cap (infinite friction), or with --law frictionless normal forces only. Reports the modulus "
                  "from R -> F (bulk (dsigma_kk/3)/de\n"
                  "or shear_12 = C66 = dsigma_12/dgamma_12, Pa) and the irreversibility zeta (contact displacements)\n"
                  "and chi (contact forces), as mean of ratios and ratio of sums.");
  command.option("FILE", a->file, "Packing file (granmod pack)").required();
  command
      .option("--mode", a->mode,
              "volume (eps = (e/3) I), shear (eps_12 = eps_21 = g/2) or tensor (six probes, one per Voigt "
              "component, each from R: the full stiffness tensor and its isotropic moduli)")
      .show_default();
  command
      .option("--law", a->law,
              "The probe's contact law: no-slip (the paper's: Hertz-Mindlin springs and rotations, nothing "
              "slides) or frictionless (normal Hertz forces only: no tangential springs, no rotational degrees "
              "of freedom; the jamming literature's, isostatic at Z = 6), for every probe, --linear and --ladder")
      .show_default();
  command.option("--strain", a->strain,
                 "Compression-positive strain e or g; default: the size that changes the stress by "
                 "about 1 % of p, from the affine moduli");
  command.option("--tolerance", a->tolerance, "Relaxation: largest net force on the backbone / mean contact force")
      .show_default();
  command.option("--threads", a->threads, "OpenMP threads").show_default();
  command.option("--max-steps", a->max_steps, "Time steps allowed per relaxation").show_default();
  command.flag("--central", a->central, "Also relax -strain from R and report the central-difference modulus");
  command.flag(
      "--linear", a->linear,
      "Instead of the nonlinear probe: the linear response of the contact network as it stands "
      "(6x6 elastic tensor, isotropic bulk and shear_iso moduli, shear_12; floppy and negative modes, residual, "
      "iterations, factor size, peak memory, seconds per stage)");
  command.flag("--tangential-turning", a->tangential_turning,
               "With --linear: include the tangential forces turning with their contacts (the DEM projects its "
               "springs into the turned tangent plane; terms of order |T| / (K_T l), beside the prestress "
               "term's): K is then not symmetric; for comparison with the default, which leaves them out");
  command.flag("--ladder", a->ladder,
               "The ladder of models on this packing, each with its wall time and its error against the "
               "nonlinear six-component probe: theory_exponential, theory_fitted (paper's closed form with "
               "the packing's Z*, phi, p), affine, local_particle, local_pair, linear_response, nonlinear");
  command.flag("--modes", a->modes,
               "With --ladder: also the kinematic counts of granmod modes under the no-slip law (mechanisms, "
               "rollers, self-stresses, the generalised isostatic Z, negative modes among the 20 lowest), as "
               "sweep --modes' columns; about 3x the linear response");
  command.option("--brackets", a->brackets,
                 "With --ladder: a refit file of granmod fit-theory, for a theory_refit rung after theory_fitted "
                 "(warned outside the refit's data)");
  command.flag("--quiet", a->quiet, "No progress on stderr");
  command.flag("--progress", a->progress,
               "With --ladder: a line per rung on stderr even when it is not a terminal (batch logs)");
  command
      .option("--solver", a->solver,
              "Linear response solver: cholmod-minres (MINRES on the exact matrix, preconditioned by a "
              "CHOLMOD supernodal Cholesky of springs + |prestress|; relative residual 1e-10), ldlt "
              "(Eigen sparse LDL^T: exact, counts negative modes, slow above ~20,000 degrees of freedom), "
              "cg (Jacobi conjugate gradients, residual 1e-6; stalls near isostaticity) or auto "
              "(conjugate gradients to 3e-5 where Z* is at least 1 above isostatic and they promise "
              "to be cheap, else cholmod-minres; `solver` in the output says which and why). "
              "--threads sets the BLAS threads of the factorisation and the OpenMP threads of CG")
      .show_default();
  command.option("--format", a->format, "table or json").show_default();
  command.option("--vtk", a->vtk,
                 "Write the states R, F and B as ParaView files into this folder (as export-vtk, plus each\n"
                 "particle's displacement from R and its non-affine part, x - (I + grad u) x_R), with\n"
                 "NAME_probe.pvd stepping through them");
  command.option("--contact-ratios", a->contact_ratios,
                 "Write each contact's |x(B) - x(R)| / |x(F) - x(R)| as CSV (first_id, second_id, zeta_ratio, "
                 "chi_ratio; empty below the floor) to this file ('-': stdout, the report then on stderr)");
  command.takes_scene_file(a->scene_file);
  command.run = [a] { return run_probe_command(*a); };
  return command;
}

}  // namespace granmod::cli
