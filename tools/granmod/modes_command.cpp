// granmod modes: the kinematic condition of a packing (SPEC 10): the rank of its rigidity matrix
// under the frictionless and the no-slip reading, what it counts, and the lowest modes of the
// dynamical matrix under each.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/modes.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/rigidity.hpp"
#include "granmod/interop/vtk.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/file_set.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/workflows/modes_report.hpp"

namespace granmod::cli {
namespace {

using namespace granmod::dem;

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
};

struct LawResult {
  RigidityReport rigidity;
  std::optional<ModesReport> modes;
};

Table modes_table(const std::vector<LawResult>& results) {
  Table table({"law", "mode", "omega2_rad2_per_s2", "omega_rad_per_s", "participation_ratio", "largest_particle_id",
               "largest_share", "largest_particle_contacts"});
  for (const auto& r : results) {
    if (!r.modes) continue;
    for (std::size_t k = 0; k < r.modes->modes.size(); ++k) {
      const Mode& m = r.modes->modes[k];
      table.add_row({to_string(r.modes->law), std::to_string(k + 1), exact(m.eigenvalue), rounded(m.frequency, 6),
                     rounded(m.participation_ratio, 4), std::to_string(m.largest_particle), rounded(m.largest_share, 4),
                     std::to_string(m.largest_particle_contacts)});
    }
  }
  return table;
}

void print_modes_summary(const ModesReport& r) {
  std::cout << to_string(r.law) << " modes: " << r.modes.size() << " lowest of " << r.degrees_of_freedom
            << " degrees of freedom (" << r.particles << " particles, " << r.rattlers << " rattlers left out, the 3 "
            << "translations projected out), " << r.negative << " negative (unstable), " << r.zero
            << " zero; mean omega^2 scale " << rounded(r.mean_diagonal, 4) << " rad^2/s^2; " << r.solver;
  if (r.operator_applications > 0)
    std::cout << ", shift " << rounded(r.shift, 4) << " rad^2/s^2 (" << r.factorisations << " factorisations), "
              << r.operator_applications << " solves, factor non-zeros " << rounded(r.factor_nonzeros, 3);
  std::cout << "; " << rounded(r.seconds_assemble + r.seconds_factor + r.seconds_eigen, 3) << " s\n";
}

void add_rows(Table& table, const RigidityReport& r) {
  for (const auto* part : {&r.whole, &r.backbone}) {
    const RigidityCounts& c = *part;
    table.add_row({to_string(r.law), part == &r.whole ? "whole" : "backbone", std::to_string(c.particles),
                   std::to_string(c.contacts), std::to_string(c.sliding_contacts), rounded(c.z, 5),
                   std::to_string(c.degrees_of_freedom), std::to_string(c.constraints), std::to_string(c.rank),
                   std::to_string(c.mechanisms), std::to_string(c.self_stresses), std::to_string(c.maxwell_count),
                   rounded(c.smallest_pivot, 3), rounded(c.tolerance_used, 3)});
  }
}

void print_classes(const RigidityReport& r) {
  const auto& m = r.mechanism_classes;
  std::cout << to_string(r.law) << ": mechanisms " << m.on_rattlers << " on rattlers, " << m.rollers << " rollers, "
            << m.other_single_particle << " on other single particles, " << m.extended << " extended; backbone Z "
            << rounded(r.backbone.z, 4) << " against the isostatic " << rounded(r.isostatic_z, 4)
            << "; sliding: " << r.sliding_rule << "; " << rounded(r.seconds, 3) << " s\n";
}

RigidityOptions rigidity_options(const ModesArguments& a) {
  RigidityOptions options;
  options.rank_tolerance = parse_number("--rank-tolerance", a.rank_tolerance);
  if (!(options.rank_tolerance >= 0 && options.rank_tolerance < 1))
    throw UsageError("--rank-tolerance: must be in [0, 1) (0: SuiteSparseQR's default), got '" + a.rank_tolerance +
                     "'");
  options.mobilised_tolerance =
      parse_in_open_interval("--mobilised-tolerance", a.mobilised_tolerance, 0.0, 1.0, "(0, 1)");
  return options;
}

ModesOptions modes_options(const ModesArguments& a) {
  ModesOptions options;
  options.count = parse_whole_number("--count", a.count, 0, 1e6);
  const std::string solver = parse_choice("--solver", a.solver, {"automatic", "dense", "lanczos"});
  options.solver = solver == "dense"     ? ModeSolver::dense
                   : solver == "lanczos" ? ModeSolver::lanczos
                                         : ModeSolver::automatic;
  options.threads = parse_thread_count("--threads", a.threads);
  return options;
}

void print_table(const std::string& file, const std::vector<LawResult>& results) {
  Table table({"law", "part", "particles", "contacts", "sliding", "Z", "dofs", "constraints", "rank", "mechanisms",
               "self_stresses", "maxwell_count", "smallest_pivot", "rank_tolerance"});
  for (const auto& r : results) add_rows(table, r.rigidity);
  std::cout << "rigidity of " << file << " (mechanisms = dofs - rank - 3 rigid translations; self-stresses = "
            << "constraints - rank; Maxwell's count = dofs - constraints)\n";
  table.write_aligned(std::cout);
  for (const auto& r : results) print_classes(r.rigidity);
  for (const auto& r : results)
    if (r.modes) print_modes_summary(*r.modes);
  bool any = false;
  for (const auto& r : results) any = any || (r.modes && !r.modes->modes.empty());
  if (any) modes_table(results).write_aligned(std::cout);
}

// The packing with each mode's shape as point vectors: LAW_mode_KK_u (translation, scaled so
// that the largest is 1 m) and, no-slip, LAW_mode_KK_theta (rad, on the same scale).
void write_vtk(const std::string& folder, const std::string& file, const MeasuredScene& state,
               const std::vector<LawResult>& results) {
  interop::VtkState vtk{std::filesystem::path(file).stem().string() + "_modes", &state, {}, {}, {}};
  for (const auto& r : results) {
    if (!r.modes) continue;
    std::string law = to_string(r.modes->law);
    std::replace(law.begin(), law.end(), '-', '_');
    for (std::size_t k = 0; k < r.modes->modes.size(); ++k) {
      const std::string index = (k + 1 < 10 ? "0" : "") + std::to_string(k + 1);
      const Mode& m = r.modes->modes[k];
      vtk.more.push_back({law + "_mode_" + index + "_u", m.translation});
      if (r.modes->law == ConstraintLaw::no_slip) vtk.more.push_back({law + "_mode_" + index + "_theta", m.rotation});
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

int run_modes(const ModesArguments& a) {
  const std::string law = parse_choice("--law", a.law, {"both", "frictionless", "no-slip"});
  const std::string format = parse_choice("--format", a.format, {"table", "csv", "json"});
  RigidityOptions options = rigidity_options(a);
  ModesOptions mode_options = modes_options(a);
  if (!a.modes_csv.empty()) {
    if (mode_options.count == 0) throw UsageError("--modes-csv: needs modes (--count 0 asks for none)");
    io::require_writable_file("--modes-csv", a.modes_csv);
  }
  if (!a.vtk.empty()) {
    if (mode_options.count == 0) throw UsageError("--vtk: needs modes (--count 0 asks for none)");
    io::require_writable_folder("--vtk", a.vtk);
  }
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  MeasuredScene state;
  as_input_error([&] { state = measure_scene(data.scene); }, a.file + ": ");
  std::vector<LawResult> results;
  for (const auto each : {ConstraintLaw::frictionless, ConstraintLaw::no_slip}) {
    if (law != "both" && law != to_string(each)) continue;
    options.law = mode_options.law = each;
    LawResult r;
    with_option(a.file, [&] { r.rigidity = rigidity(state, options); });
    // A reading under which every particle rattles (a frictional packing read frictionless) has
    // no backbone and no modes to report; its counts say so.
    if (mode_options.count > 0 && r.rigidity.backbone.contacts > 0)
      with_option(a.file, [&] { r.modes = soft_modes(state.scene, mode_options); });
    results.push_back(std::move(r));
  }
  if (!a.modes_csv.empty()) {
    std::ostringstream csv;
    modes_table(results).write_csv(csv);
    try {
      io::write_file_atomically(a.modes_csv, csv.str());
    } catch (const std::runtime_error& error) {
      throw UsageError(std::string("--modes-csv: ") + error.what());
    }
  }
  if (!a.vtk.empty()) write_vtk(a.vtk, a.file, state, results);
  if (format == "json") {
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const auto& r : results) {
      nlohmann::ordered_json one = workflows::rigidity_json(r.rigidity);
      one["modes"] = r.modes ? workflows::modes_json(*r.modes) : nlohmann::ordered_json(nullptr);
      out.push_back(one);
    }
    nlohmann::ordered_json document = {{"rigidity", out},
                                       {"parameters", {{"file", a.file}, {"granmod_version", GRANMOD_VERSION}}}};
    std::cout << document.dump(2) << '\n';
  } else if (format == "csv") {
    Table table({"law", "part", "particles", "contacts", "sliding", "Z", "dofs", "constraints", "rank", "mechanisms",
                 "self_stresses", "maxwell_count", "smallest_pivot", "rank_tolerance"});
    for (const auto& r : results) add_rows(table, r.rigidity);
    table.write_csv(std::cout);
  } else {
    print_table(a.file, results);
  }
  return 0;
}

}  // namespace

Command modes_command() {
  auto a = std::make_shared<ModesArguments>();
  Command command("modes",
                  "The kinematic condition of a packing (SPEC 10): the rigidity matrix of its contact network, its\n"
                  "rank by SuiteSparseQR's rank-revealing sparse QR, and what the rank counts, on the whole packing\n"
                  "and on its backbone (rattlers removed iteratively: fewer than 4 contacts frictionless, 2 no-slip):\n"
                  "mechanisms (motions that change no contact, beyond the cell's 3 rigid translations), states of\n"
                  "self-stress and Maxwell's count. Two readings: frictionless (one normal row per contact,\n"
                  "translations only, isostatic at Z = 6) and no-slip (the probe's law: three rows per sticking\n"
                  "contact, rotations as rho = R theta, isostatic at Z = 4; a contact at the Coulomb limit of the\n"
                  "packing's friction keeps its normal row only, and the isostatic Z becomes 4 + (4/3) sliding /\n"
                  "particles). Mechanisms are sorted into those on rattlers, rollers (a sphere on two sticking\n"
                  "contacts, rolling along the chord between them), others on one sphere, and extended ones.\n"
                  "smallest_pivot is the smallest live |R_kk| of the QR, to set beside rank_tolerance. The soft\n"
                  "vibrational modes (eigenpairs of the dynamical matrix) are not computed yet.");
  command.option("FILE", a->file, "Packing file").required();
  command.option("--law", a->law, "both, frictionless or no-slip").show_default();
  command.option("--format", a->format, "table, csv or json").show_default();
  command
      .option("--rank-tolerance", a->rank_tolerance,
              "A QR column whose remaining 2-norm is at or below this is dependent (the matrix's entries are\n"
              "direction cosines); 0: SuiteSparseQR's default, 20 (rows + columns) eps max column norm")
      .show_default();
  command
      .option("--mobilised-tolerance", a->mobilised_tolerance,
              "A contact with |T| >= (1 - this) mu P is at the Coulomb limit (no-slip reading)")
      .show_default();
  command.option("--count", a->count, "Lowest modes per reading; 0 for the rigidity counts alone").show_default();
  command
      .option("--solver", a->solver,
              "automatic (dense to 300 degrees of freedom, else shift-invert Lanczos on a CHOLMOD factor,\n"
              "dense to 4,000 where Lanczos refuses), dense or lanczos")
      .show_default();
  command.option("--threads", a->threads, "OpenBLAS threads for the Lanczos solver's factor").show_default();
  command.option("--modes-csv", a->modes_csv, "Write the modes as CSV (one row per mode and reading)");
  command.option("--vtk", a->vtk,
                 "Write DIR/STEM_modes.pvd (ParaView): the packing with each mode's shape as point vectors\n"
                 "LAW_mode_KK_u (translation, the largest 1 m) and LAW_mode_KK_theta (rotation, rad, no-slip)");
  command.run = [a] { return run_modes(*a); };
  return command;
}

}  // namespace granmod::cli
