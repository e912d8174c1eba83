// granmod modes: the kinematic condition of a packing (SPEC 10): the rank of its rigidity matrix
// under the frictionless and the no-slip reading, and what it counts.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/rigidity.hpp"
#include "granmod/workflows/rigidity_report.hpp"

namespace granmod::cli {
namespace {

using namespace granmod::dem;

struct ModesArguments {
  std::string file;
  std::string law = "both";
  std::string format = "table";
  std::string rank_tolerance = "0";
  std::string mobilised_tolerance = "1e-6";
};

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

int run_modes(const ModesArguments& a) {
  const std::string law = parse_choice("--law", a.law, {"both", "frictionless", "no-slip"});
  const std::string format = parse_choice("--format", a.format, {"table", "csv", "json"});
  RigidityOptions options;
  options.rank_tolerance = parse_number("--rank-tolerance", a.rank_tolerance);
  if (!(options.rank_tolerance >= 0 && options.rank_tolerance < 1))
    throw UsageError("--rank-tolerance: must be in [0, 1) (0: SuiteSparseQR's default), got '" + a.rank_tolerance +
                     "'");
  options.mobilised_tolerance =
      parse_in_open_interval("--mobilised-tolerance", a.mobilised_tolerance, 0.0, 1.0, "(0, 1)");
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  MeasuredScene state;
  as_input_error([&] { state = measure_scene(data.scene); }, a.file + ": ");
  std::vector<RigidityReport> reports;
  for (const auto each : {ConstraintLaw::frictionless, ConstraintLaw::no_slip}) {
    if (law != "both" && law != to_string(each)) continue;
    options.law = each;
    with_option(a.file, [&] { reports.push_back(rigidity(state, options)); });
  }
  if (format == "json") {
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const auto& r : reports) out.push_back(workflows::rigidity_json(r));
    nlohmann::ordered_json document = {{"rigidity", out},
                                       {"parameters", {{"file", a.file}, {"granmod_version", GRANMOD_VERSION}}}};
    std::cout << document.dump(2) << '\n';
    return 0;
  }
  Table table({"law", "part", "particles", "contacts", "sliding", "Z", "dofs", "constraints", "rank", "mechanisms",
               "self_stresses", "maxwell_count", "smallest_pivot", "rank_tolerance"});
  for (const auto& r : reports) add_rows(table, r);
  if (format == "csv") {
    table.write_csv(std::cout);
    return 0;
  }
  std::cout << "rigidity of " << a.file << " (mechanisms = dofs - rank - 3 rigid translations; self-stresses = "
            << "constraints - rank; Maxwell's count = dofs - constraints)\n";
  table.write_aligned(std::cout);
  for (const auto& r : reports) print_classes(r);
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
  command.run = [a] { return run_modes(*a); };
  return command;
}

}  // namespace granmod::cli
