// granmod modes: the kinematic condition of a packing (SPEC 10) under the frictionless and the
// no-slip reading: the rank of its rigidity matrix and what it counts, the lowest modes of its
// dynamical matrix and its density of states (workflows/modes_analysis.hpp).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/interop/vtk.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/file_set.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/workflows/modes_analysis.hpp"

namespace granmod::cli {
namespace {

using namespace granmod::dem;
using workflows::ModesAnalysis;

struct ModesArguments {
  std::string file;
  std::string law = "both";
  std::string format = "table";
  std::string rank_tolerance = "0";
  std::string mobilised_tolerance = "1e-6";
  std::string count = "20";
  std::string solver = "automatic";
  std::string threads = "1";
  std::string modes_csv;
  std::string vtk;
  bool density = false;
  bool tangential_turning = false;
  bool no_rank = false;
  std::string dos_csv;
  std::string dos_method = "automatic";
  std::string dos_bins = "100";
  std::string dos_moments = "1000";
  std::string dos_vectors = "16";
};

Table rigidity_table(const ModesAnalysis& analysis) {
  Table table({"law", "part", "particles", "contacts", "sliding", "Z", "dofs", "constraints", "rank", "mechanisms",
               "self_stresses", "maxwell_count", "smallest_pivot", "rank_tolerance"});
  for (const auto& reading : analysis.readings) {
    const RigidityReport& r = reading.rigidity;
    for (const auto* part : {&r.whole, &r.backbone}) {
      const RigidityCounts& c = *part;
      // Without the rank (--no-rank) its counts are empty cells.
      const auto ranked = [&](const std::string& text) { return c.ranked ? text : std::string(); };
      table.add_row({to_string(r.law), part == &r.whole ? "whole" : "backbone", std::to_string(c.particles),
                     std::to_string(c.contacts), std::to_string(c.sliding_contacts), rounded(c.z, 5),
                     std::to_string(c.degrees_of_freedom), std::to_string(c.constraints),
                     ranked(std::to_string(c.rank)), ranked(std::to_string(c.mechanisms)),
                     ranked(std::to_string(c.self_stresses)), std::to_string(c.maxwell_count),
                     ranked(rounded(c.smallest_pivot, 3)), ranked(rounded(c.tolerance_used, 3))});
    }
  }
  return table;
}

Table modes_table(const ModesAnalysis& analysis) {
  Table table({"law", "mode", "omega2_rad2_per_s2", "omega_rad_per_s", "participation_ratio", "largest_particle_id",
               "largest_share", "largest_particle_contacts"});
  for (const auto& reading : analysis.readings) {
    if (!reading.modes) continue;
    for (std::size_t k = 0; k < reading.modes->modes.size(); ++k) {
      const Mode& m = reading.modes->modes[k];
      table.add_row({to_string(reading.modes->law), std::to_string(k + 1), exact(m.eigenvalue), rounded(m.frequency, 6),
                     rounded(m.participation_ratio, 4), std::to_string(m.largest_particle), rounded(m.largest_share, 4),
                     std::to_string(m.largest_particle_contacts)});
    }
  }
  return table;
}

Table density_table(const ModesAnalysis& analysis) {
  Table table({"law", "omega_rad_per_s", "density_s_per_rad", "density_over_omega2_s3_per_rad3"});
  for (const auto& reading : analysis.readings) {
    if (!reading.density) continue;
    const DensityOfStates& d = *reading.density;
    for (std::size_t b = 0; b < d.omega.size(); ++b)
      table.add_row({to_string(d.law), exact(d.omega[b]), exact(d.density[b]), exact(d.density_over_omega2[b])});
  }
  return table;
}

void print_reading(const workflows::ReadingAnalysis& reading) {
  const RigidityReport& r = reading.rigidity;
  const auto& c = r.mechanism_classes;
  std::cout << to_string(r.law) << ": mechanisms ";
  if (r.backbone.ranked) std::cout << c.on_rattlers << " on rattlers, ";
  std::cout << c.rollers << " rollers, " << c.other_single_particle << " on other single particles, ";
  std::cout << (r.backbone.ranked ? std::to_string(c.extended) + " extended" : "the rest not counted (--no-rank)")
            << "; backbone Z " << rounded(r.backbone.z, 4) << " against the isostatic " << rounded(r.isostatic_z, 4)
            << "; sliding: " << r.sliding_rule << "; " << rounded(r.seconds, 3) << " s\n";
  if (reading.modes) {
    const ModesReport& m = *reading.modes;
    std::cout << "  modes: the " << m.modes.size() << " lowest of " << m.degrees_of_freedom << " degrees of freedom ("
              << m.particles << " particles, " << m.rattlers
              << " rattlers left out, the 3 translations projected out), " << m.negative << " negative (unstable), "
              << m.zero << " zero; mean omega^2 scale " << rounded(m.mean_diagonal, 4) << " rad^2/s^2; " << m.solver;
    if (m.operator_applications > 0)
      std::cout << ", shift " << rounded(m.shift, 4) << " rad^2/s^2 (" << m.factorisations << " factorisations), "
                << m.operator_applications << " solves, factor non-zeros " << rounded(m.factor_nonzeros, 3);
    std::cout << "; " << rounded(m.seconds_assemble + m.seconds_factor + m.seconds_eigen, 3) << " s\n";
  }
  if (reading.density) {
    const DensityOfStates& d = *reading.density;
    std::cout << "  density of states: omega* (boson peak) "
              << (std::isfinite(d.omega_star) ? rounded(d.omega_star, 4) + " rad/s"
                                              : "unresolved (D / omega^2 still rising at the lowest resolved omega)")
              << ", resolution " << rounded(d.omega_resolution, 3) << " rad/s at the low end, omega_max "
              << rounded(d.omega_max, 4) << " rad/s; " << d.method << "; " << rounded(d.seconds, 3) << " s\n";
  }
}

workflows::ModesRequest request_of(const ModesArguments& a) {
  workflows::ModesRequest request;
  const std::string law = parse_choice("--law", a.law, {"both", "frictionless", "no-slip"});
  if (law != "both") request.laws = {law == "no-slip" ? ConstraintLaw::no_slip : ConstraintLaw::frictionless};
  request.rigidity.rank_tolerance = parse_number("--rank-tolerance", a.rank_tolerance);
  if (!(request.rigidity.rank_tolerance >= 0 && request.rigidity.rank_tolerance < 1))
    throw UsageError("--rank-tolerance: must be in [0, 1) (0: SuiteSparseQR's default), got '" + a.rank_tolerance +
                     "'");
  request.rigidity.mobilised_tolerance =
      parse_in_open_interval("--mobilised-tolerance", a.mobilised_tolerance, 0.0, 1.0, "(0, 1)");
  request.rigidity.rank = !a.no_rank;
  request.modes.count = parse_whole_number("--count", a.count, 0, 1e6);
  const std::string solver = parse_choice("--solver", a.solver, {"automatic", "dense", "lanczos"});
  request.modes.solver = solver == "dense"     ? ModeSolver::dense
                         : solver == "lanczos" ? ModeSolver::lanczos
                                               : ModeSolver::automatic;
  request.modes.threads = parse_thread_count("--threads", a.threads);
  request.modes.tangential_turning = a.tangential_turning;
  if (a.density || !a.dos_csv.empty()) {
    DensityOfStatesOptions d;
    const std::string method = parse_choice("--dos-method", a.dos_method, {"automatic", "dense", "kpm"});
    d.method = method == "dense" ? DensityMethod::dense
               : method == "kpm" ? DensityMethod::kernel_polynomial
                                 : DensityMethod::automatic;
    d.bins = parse_whole_number("--dos-bins", a.dos_bins, 2, 1e5);
    d.moments = parse_whole_number("--dos-moments", a.dos_moments, 10, 1e6);
    d.vectors = parse_whole_number("--dos-vectors", a.dos_vectors, 1, 1e4);
    d.threads = request.modes.threads;
    d.tangential_turning = a.tangential_turning;
    request.density = d;
  }
  return request;
}

// The packing with each mode's shape as point vectors: LAW_mode_KK_u (translation, scaled so
// that the largest is 1 m) and, no-slip, LAW_mode_KK_theta (rad, on the same scale).
void write_vtk(const std::string& folder, const std::string& file, const ModesAnalysis& analysis) {
  interop::VtkState vtk{std::filesystem::path(file).stem().string() + "_modes", &analysis.state, {}, {}, {}};
  for (const auto& reading : analysis.readings) {
    if (!reading.modes) continue;
    std::string law = to_string(reading.modes->law);
    std::replace(law.begin(), law.end(), '-', '_');
    for (std::size_t k = 0; k < reading.modes->modes.size(); ++k) {
      const std::string index = (k + 1 < 10 ? "0" : "") + std::to_string(k + 1);
      const Mode& m = reading.modes->modes[k];
      vtk.more.push_back({law + "_mode_" + index + "_u", m.translation});
      if (reading.modes->law == ConstraintLaw::no_slip)
        vtk.more.push_back({law + "_mode_" + index + "_theta", m.rotation});
    }
  }
  try {
    io::FileSet set(folder);
    const auto files = interop::add_vtk_state(set, vtk);
    interop::add_vtk_collection(set, vtk.name + ".pvd", {files});
    set.commit();
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--vtk: ") + error.what());
  }
}

void write_csv(const std::string& option, const std::string& path, const Table& table) {
  std::ostringstream csv;
  table.write_csv(csv);
  try {
    io::write_file_atomically(path, csv.str());
  } catch (const std::runtime_error& error) {
    throw UsageError(option + ": " + error.what());
  }
}

int run_modes(const ModesArguments& a) {
  const std::string format = parse_choice("--format", a.format, {"table", "csv", "json"});
  const workflows::ModesRequest request = request_of(a);
  for (const auto& [option, path] : {std::pair{"--modes-csv", a.modes_csv}, {"--vtk", a.vtk}}) {
    if (path.empty()) continue;
    if (request.modes.count == 0) throw UsageError(std::string(option) + ": needs modes (--count 0 asks for none)");
    option == std::string("--vtk") ? io::require_writable_folder(option, path)
                                   : io::require_writable_file(option, path);
  }
  if (!a.dos_csv.empty()) io::require_writable_file("--dos-csv", a.dos_csv);
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  ModesAnalysis analysis;
  with_option(a.file, [&] { analysis = workflows::analyse_modes(data.scene, request); });
  if (!a.modes_csv.empty()) write_csv("--modes-csv", a.modes_csv, modes_table(analysis));
  if (!a.dos_csv.empty()) write_csv("--dos-csv", a.dos_csv, density_table(analysis));
  if (!a.vtk.empty()) write_vtk(a.vtk, a.file, analysis);
  if (format == "json") {
    nlohmann::ordered_json document = workflows::modes_analysis_json(analysis);
    document["parameters"] = {
        {"file", a.file}, {"tangential_turning", a.tangential_turning}, {"granmod_version", GRANMOD_VERSION}};
    std::cout << document.dump(2) << '\n';
  } else if (format == "csv") {
    rigidity_table(analysis).write_csv(std::cout);
  } else {
    std::cout << "rigidity of " << a.file << " (mechanisms = dofs - rank - 3 rigid translations; self-stresses = "
              << "constraints - rank; Maxwell's count = dofs - constraints)\n";
    rigidity_table(analysis).write_aligned(std::cout);
    for (const auto& reading : analysis.readings) print_reading(reading);
    if (request.modes.count > 0) modes_table(analysis).write_aligned(std::cout);
  }
  return 0;
}

void add_options(Command& command, ModesArguments& a) {
  command.option("FILE", a.file, "Packing file").required();
  command.option("--law", a.law, "both, frictionless or no-slip").show_default();
  command.option("--format", a.format, "table, csv (the rigidity counts) or json (everything)").show_default();
  command
      .option("--rank-tolerance", a.rank_tolerance,
              "A QR column whose remaining 2-norm is at or below this is dependent (the matrix's entries are\n"
              "direction cosines); 0: SuiteSparseQR's default, 20 (rows + columns) eps max column norm")
      .show_default();
  command.flag("--no-rank", a.no_rank,
               "Skip the QR: the counts that need the rank (rank, mechanisms, self-stresses, the rattlers' and\n"
               "extended mechanisms) are left empty (null in JSON); the rest, the modes and the density stay. The\n"
               "QR is the dearest step at large N (about 8 minutes and 24 GB at 80,000 spheres)");
  command
      .option("--mobilised-tolerance", a.mobilised_tolerance,
              "A contact with |T| >= (1 - this) mu P is at the Coulomb limit (no-slip reading)")
      .show_default();
  command.option("--count", a.count, "Lowest modes per reading; 0 for none").show_default();
  command
      .option("--solver", a.solver,
              "automatic (dense to 300 degrees of freedom, else shift-invert Lanczos on a CHOLMOD factor,\n"
              "dense to 4,000 where Lanczos refuses), dense or lanczos")
      .show_default();
  command.option("--threads", a.threads, "Threads: the Lanczos factor's OpenBLAS, the density's products")
      .show_default();
  command.option("--modes-csv", a.modes_csv, "Write the modes as CSV (one row per mode and reading)");
  command.option("--vtk", a.vtk,
                 "Write DIR/STEM_modes.pvd (ParaView): the packing with each mode's shape as point vectors\n"
                 "LAW_mode_KK_u (translation, the largest 1 m) and LAW_mode_KK_theta (rotation, rad, no-slip)");
  command.flag("--tangential-turning", a.tangential_turning,
               "No-slip reading: include the tangential forces turning with their contacts (as probe --linear\n"
               "--tangential-turning); the stiffness is then not symmetric and its symmetric part is used, in\n"
               "the modes and the density of states");
  command.flag("--density-of-states", a.density, "Also D(omega) over the whole band and omega* (the boson peak)");
  command.option("--dos-csv", a.dos_csv, "Write D(omega) as CSV (implies --density-of-states)");
  command.option("--dos-method", a.dos_method, "automatic (dense to 3,000 degrees of freedom), dense or kpm")
      .show_default();
  command.option("--dos-bins", a.dos_bins, "Bins of omega over [0, omega_max]").show_default();
  command
      .option("--dos-moments", a.dos_moments, "kpm: Chebyshev moments (resolution ~ 1.6 omega_max / moments in omega)")
      .show_default();
  command.option("--dos-vectors", a.dos_vectors, "kpm: random vectors of the stochastic trace").show_default();
}

}  // namespace

Command modes_command() {
  auto a = std::make_shared<ModesArguments>();
  Command command("modes",
                  "The kinematic condition of a packing (SPEC 10, docs/modes.md), under two readings: frictionless\n"
                  "(one normal row per contact, translations only, isostatic at Z = 6) and no-slip (the probe's law:\n"
                  "three rows per sticking contact, rotations as rho = R theta, isostatic at Z = 4; a contact at the\n"
                  "Coulomb limit of the packing's friction keeps its normal row only, and the isostatic Z becomes\n"
                  "4 + (4/3) sliding / particles). For each: the rank of the rigidity matrix by SuiteSparseQR's\n"
                  "rank-revealing QR and what it counts on the whole packing and its backbone (rattlers removed\n"
                  "iteratively: fewer than 4 contacts frictionless, 2 no-slip): mechanisms (beyond the cell's 3\n"
                  "translations), states of self-stress, Maxwell's count, the mechanisms on rattlers, rollers (a\n"
                  "sphere on two sticking contacts), other single spheres and extended ones; smallest_pivot, the\n"
                  "smallest live |R_kk|, beside rank_tolerance. Then the lowest --count modes of the dynamical\n"
                  "matrix M^-1/2 (K0 - G) M^-1/2 (the linear response's stiffness with its prestress term on the\n"
                  "backbone; masses m and (2/5) m R^2): omega^2 (rad^2/s^2; negative: an instability), omega (rad/s,\n"
                  "signed), the participation ratio (1 spread evenly, 1/N on one particle) and the particle carrying\n"
                  "most of the mode; and with --density-of-states D(omega) (s/rad, the fraction of modes per unit\n"
                  "omega) and omega*, the boson peak: the maximum of D / omega^2 clear of the zero modes.");
  add_options(command, *a);
  command.run = [a] { return run_modes(*a); };
  return command;
}

}  // namespace granmod::cli
