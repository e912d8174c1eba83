// granmod predict: closed-form moduli from Z, phi and p0 (SPEC 2-4).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/limits.hpp"
#include "granmod/dem/materials.hpp"
#include "granmod/theory/prediction.hpp"
#include "granmod/theory/refit.hpp"
#include "granmod/workflows/make_packing.hpp"
#include "granmod/workflows/prediction_columns.hpp"
#include "granmod/workflows/refit_file.hpp"
#include "scene_flags.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::theory;

struct PredictArguments {
  std::string coordination = "4:7:0.5,22/3";
  std::string solid_fraction = "0.64";
  std::string pressure = "1e5";
  std::string material = "glass";
  std::string shear_modulus;  // empty: the material's
  std::string poisson_ratio;
  std::string diameter = "2e-4";
  SceneArguments sizes;    // the size flags alone
  std::string scene_file;  // --scene or --config, for the provenance
  std::string rattler_fraction;
  std::string forces = "exponential";
  std::string bulk_bracket = "corrected";
  bool extrapolate = false;
  std::string brackets;  // a refit file (fit-theory --out)
  std::string format = "table";
};

struct PredictPoint {
  double coordination;
  double pressure;
  Prediction prediction;
  std::optional<std::array<double, workflows::refit_columns.size()>> refit;  // with --brackets, in refit_columns' order
};

ordered_json moduli_json(const Moduli<double>& moduli) { return {{"bulk", moduli.bulk}, {"shear_iso", moduli.shear}}; }

ordered_json point_json(const PredictPoint& point, const PredictionRequest& request, const PredictArguments& arguments,
                        const dem::SizeDistribution& sizes) {
  const Prediction& p = point.prediction;
  const PackingState& packing = request.packing;
  ordered_json inputs = {{"Z", point.coordination},
                         {"coordination_count",
                          packing.count() == CoordinationCount::every_particle ? "every_particle" : "without_rattlers"},
                         {"rattler_fraction", packing.rattler_fraction()},
                         {"phi", packing.solid_fraction()},
                         {"p0", point.pressure},
                         {"shear_modulus", request.material.shear_modulus()},
                         {"poisson", request.material.poisson_ratio()},
                         {"diameter", request.material.diameter()},
                         {"sizes", workflows::sizes_json(sizes)},
                         {"forces", request.forces.name},
                         {"stiffness_factor", request.forces.stiffness_factor},
                         {"bulk_bracket", arguments.bulk_bracket},
                         {"extrapolate", arguments.extrapolate},
                         {"granmod_version", GRANMOD_VERSION}};
  if (!arguments.scene_file.empty()) inputs["scene_file"] = arguments.scene_file;
  ordered_json out = {
      {"inputs", inputs},
      {"contact", {{"P_mean", p.mean_normal_force}, {"K_N", p.normal_stiffness}, {"K_T", p.tangential_stiffness}}},
      {"size_factor", p.size_factor},
      {"average_strain", moduli_json(p.average_strain)},
      {"fluctuation", moduli_json(p.fluctuation)},
      {"normalised",
       {{"average_strain_over_phi_KN_over_pi_d", moduli_json(p.normalised.average_strain)},
        {"fluctuation_over_phi_KN_over_pi_d", moduli_json(p.normalised.fluctuation)},
        {"fluctuation_over_average_strain", moduli_json(p.normalised.fluctuation_over_average_strain)}}},
      {"warnings", p.warnings}};
  if (point.refit) {
    const auto& r = *point.refit;
    out["refit"] = moduli_json(Moduli<double>{r[0], r[1]});
    out["refit"]["normalised"] = moduli_json(Moduli<double>{r[2], r[3]});
    out["refit"]["file"] = arguments.brackets;
  }
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& line : lines) text += (text.empty() ? "" : "; ") + line;
  return text;
}

// The columns of `--format csv`, the same names as the Python module's predict().
void write_predict_csv(const std::vector<PredictPoint>& points, double phi, bool refit) {
  std::vector<std::string> columns(workflows::prediction_columns.begin(), workflows::prediction_columns.end());
  if (refit) columns.insert(columns.end(), workflows::refit_columns.begin(), workflows::refit_columns.end());
  columns.push_back("warnings");
  Table table(columns);
  for (const auto& point : points) {
    const Prediction& p = point.prediction;
    std::vector<std::string> row;
    for (double v : workflows::prediction_values(point.coordination, phi, point.pressure, p)) row.push_back(exact(v));
    if (refit) {
      for (double v : *point.refit) row.push_back(exact(v));
    }
    row.push_back(joined(p.warnings));
    table.add_row(row);
  }
  table.write_csv(std::cout);
}

// With --brackets: the refit moduli of every point, refused outside the refit's data (Z*, p0,
// K_T/K_N) unless --extrapolate, which turns each reason into a warning of its row.
void add_refit(std::vector<PredictPoint>& points, const PredictArguments& arguments) {
  const RefitTheory refit = workflows::read_refit_file("--brackets", arguments.brackets);
  for (auto& point : points) {
    const workflows::RefitRow row =
        workflows::refit_row(refit, point.coordination, point.pressure, point.prediction, arguments.extrapolate);
    if (row.refused) {
      throw UsageError("--brackets: " + arguments.brackets + ": " + *row.refused +
                       (row.extrapolation_would_help ? "; pass --extrapolate to use it there" : ""));
    }
    point.refit = row.values;
  }
}

// The most points one predict prints (a million rows of CSV, about 300 MB).
constexpr double largest_grid = 1e6;
constexpr double smallest_pressure = limits::smallest_prediction_pressure;  // Pa

// Every Z and p0 of the grid checked before any is computed, and the grid's size.
void check_grid(const std::vector<double>& coordinations, const std::vector<double>& pressures, double phi, double mu,
                bool extrapolate) {
  for (double z : coordinations) {
    with_option("--z", [&] { PackingState::counting_every_particle(z, phi); });
    if (!extrapolate && (z < fluctuation_z_min - 1e-9 || z > fluctuation_z_max + 1e-9)) {
      throw UsageError("--z: " + exact(z) +
                       " is outside [4, 22/3], the range the pair-fluctuation polynomials were "
                       "fitted on; pass --extrapolate to use them there");
    }
  }
  for (double p0 : pressures) {
    with_option("--p0", [&] { mean_normal_force(PackingState::counting_every_particle(6.0, phi), 1.0, p0); });
    // Hertz contacts need overlaps far below the radius: p0 well under the grains' modulus; and
    // a micropascal, far below any granular experiment, keeps the arithmetic clear of underflow.
    if (!(p0 >= smallest_pressure && p0 < mu)) {
      throw UsageError("--p0: must be in [" + exact(smallest_pressure) + ", " + exact(mu) +
                       ") Pa (up to the grains' shear modulus, --shear-modulus), got " + exact(p0));
    }
  }
  if (static_cast<double>(coordinations.size()) * static_cast<double>(pressures.size()) > largest_grid) {
    throw UsageError("--z x --p0: " + std::to_string(coordinations.size()) + " x " + std::to_string(pressures.size()) +
                     " points, more than the " + exact(largest_grid) + " one run prints");
  }
}

// The table format: one aligned row a point, moduli in Pa.
void write_predict_table(const std::vector<PredictPoint>& points, bool with_refit) {
  std::vector<std::string> columns{
      "Z",       "p0_Pa",        "P_mean_N",   "K_N_N/m",        "K_T_N/m", "bulk_AS", "shear_iso_AS",
      "bulk_PF", "shear_iso_PF", "bulk_PF/AS", "shear_iso_PF/AS"};
  if (with_refit) columns.insert(columns.end(), {"bulk_refit", "shear_iso_refit"});
  Table table(columns);
  for (const auto& point : points) {
    const Prediction& p = point.prediction;
    std::vector<std::string> row{rounded(point.coordination),
                                 rounded(point.pressure),
                                 rounded(p.mean_normal_force),
                                 rounded(p.normal_stiffness),
                                 rounded(p.tangential_stiffness),
                                 rounded(p.average_strain.bulk),
                                 rounded(p.average_strain.shear),
                                 rounded(p.fluctuation.bulk),
                                 rounded(p.fluctuation.shear),
                                 rounded(p.normalised.fluctuation_over_average_strain.bulk, 4),
                                 rounded(p.normalised.fluctuation_over_average_strain.shear, 4)};
    if (point.refit) {
      row.push_back(rounded((*point.refit)[0]));
      row.push_back(rounded((*point.refit)[1]));
    }
    table.add_row(row);
  }
  table.write_aligned(std::cout);
}

int run_predict(const PredictArguments& arguments) {
  // Parse and check everything before printing anything: bad input leaves stdout empty.
  const std::vector<double> coordinations = parse_value_list("--z", arguments.coordination);
  const std::vector<double> pressures = parse_value_list("--p0", arguments.pressure);
  const std::string format = parse_choice("--format", arguments.format, {"table", "json", "csv"});
  const std::string bracket_name = parse_choice("--bulk-bracket", arguments.bulk_bracket, {"corrected", "printed"});

  PredictionRequest request;
  const auto preset = dem::material_preset(arguments.material);
  if (!preset) {
    throw UsageError("--material: must be one of " + dem::material_preset_names() + ", got '" + arguments.material +
                     "'");
  }
  const double mu = arguments.shear_modulus.empty() ? preset->material.elastic.shear_modulus()
                                                    : parse_number("--shear-modulus", arguments.shear_modulus);
  const double nu = arguments.poisson_ratio.empty() ? preset->material.elastic.poisson_ratio()
                                                    : parse_number("--poisson", arguments.poisson_ratio);
  const double d = parse_number("--diameter", arguments.diameter);
  with_option("--shear-modulus", [&] { Material(mu, 0.2, 1.0); });
  with_option("--poisson", [&] { Material(1.0, nu, 1.0); });
  with_option("--diameter", [&] { Material(1.0, 0.2, d); });
  request.material = Material(mu, nu, d);
  const workflows::RequestedSizes sizes = requested_sizes(arguments.sizes, d);
  request.sizes = sizes.moments;
  with_option("--forces", [&] { request.forces = parse_force_average(arguments.forces); });
  request.bulk_bracket = bracket_name == "printed" ? BulkBracket::printed : BulkBracket::corrected;
  request.extrapolation = arguments.extrapolate ? Extrapolation::allow : Extrapolation::refuse;
  const double phi = parse_number("--phi", arguments.solid_fraction);
  const bool excludes_rattlers = !arguments.rattler_fraction.empty();
  const double rattlers = excludes_rattlers ? parse_number("--rattler-fraction", arguments.rattler_fraction) : 0.0;
  with_option("--phi", [&] { PackingState::counting_every_particle(6.0, phi); });
  with_option("--rattler-fraction", [&] { PackingState::excluding_rattlers(6.0, 0.5, rattlers); });
  check_grid(coordinations, pressures, phi, mu, arguments.extrapolate);

  std::vector<PredictPoint> points;
  for (double z : coordinations) {
    for (double p0 : pressures) {
      request.packing = excludes_rattlers ? PackingState::excluding_rattlers(z, phi, rattlers)
                                          : PackingState::counting_every_particle(z, phi);
      request.pressure = p0;
      points.push_back({z, p0, predict(request), {}});
    }
  }
  if (!arguments.brackets.empty()) add_refit(points, arguments);

  if (format == "json") {
    ordered_json out = ordered_json::array();
    for (const auto& point : points) out.push_back(point_json(point, request, arguments, sizes.distribution));
    std::cout << (out.size() == 1 ? out[0] : out).dump(2) << '\n';
    return 0;
  }
  for (const auto& point : points) {
    for (const auto& warning : point.prediction.warnings) {
      std::cerr << "warning: Z = " << exact(point.coordination) << ", p0 = " << exact(point.pressure)
                << " Pa: " << warning << '\n';
    }
  }
  if (format == "csv") {
    write_predict_csv(points, phi, !arguments.brackets.empty());
    return 0;
  }
  std::cout << "# granmod predict: mu = " << exact(mu) << " Pa, nu = " << exact(nu) << ", d = " << exact(d)
            << " m, phi = " << exact(phi)
            << (excludes_rattlers ? " (Z excludes rattlers, x0 = " + exact(rattlers) + ")" : "")
            << (sizes.moments ? ", sizes " + std::string(dem::to_string(sizes.distribution.kind)) +
                                    " (size factor s = " + rounded(sizes.moments->size_factor(), 6) + ")"
                              : "")
            << ", forces " << request.forces.name << " (<f^1/3> = " << rounded(request.forces.stiffness_factor, 6)
            << "), bulk bracket " << bracket_name << "\n# AS = average strain (SPEC 2), PF = pair fluctuation (SPEC 4)"
            << (arguments.brackets.empty() ? "" : ", refit = fit-theory's closed form from " + arguments.brackets)
            << "; moduli in Pa\n";
  write_predict_table(points, !arguments.brackets.empty());
  return 0;
}

}  // namespace

Command predict_command() {
  auto arguments = std::make_shared<PredictArguments>();
  Command command("predict",
                  "Predicted bulk and shear moduli of a packing from Z, phi and p0: average strain\n"
                  "(Digby/Walton, SPEC 2) and pair fluctuation (the paper's eqs. 5-6, SPEC 4), with the\n"
                  "normal stiffness averaged over a contact-force law (SPEC 3). Output in SI units:\n"
                  "forces N, stiffnesses N/m, moduli Pa. Bulk = (dsigma_kk/3)/deps_kk; shear_iso is\n"
                  "the isotropic medium's shear modulus, dsigma_12/dgamma_12 with the engineering shear\n"
                  "strain (for an isotropic packing its C66, the simple-shear probe's shear_12).");
  command
      .option("--z", arguments->coordination,
              "Mean coordination number Z: a number, a list A,B,C, or a range A:B:STEP "
              "(inclusive); fractions like 22/3 allowed. Fitted range [4, 22/3]")
      .show_default();
  command.option("--phi", arguments->solid_fraction, "Solid fraction phi, in (0, 1)").show_default();
  command
      .option("--p0", arguments->pressure,
              "Confining pressure p0 in Pa, in [1e-6, mu): a number, list or range like --z (at most 1e6 points\n"
              "of Z x p0 in all)")
      .show_default();
  command
      .option("--material", arguments->material,
              "Grain material: " + dem::material_preset_names() + " (docs/scenes.md); the two flags below override it")
      .show_default();
  command.option("--shear-modulus", arguments->shear_modulus,
                 "Grain shear modulus mu in Pa, > 0 (default: the material's; glass 29e9)");
  command.option("--poisson", arguments->poisson_ratio,
                 "Grain Poisson ratio nu, in (-1, 0.5) (default: the material's; glass 0.2)");
  command.option("--diameter", arguments->diameter, "Grain diameter d in m, > 0 (unequal spheres: the number mean)")
      .show_default();
  add_size_flags(command, arguments->sizes);
  command.option("--rattler-fraction", arguments->rattler_fraction,
                 "Say that --z counts only the non-rattlers (Z*), a fraction 1 - X0 of the "
                 "particles; phi is then used as phi (1 - X0) (SPEC 3). Default: Z counts every "
                 "particle");
  command
      .option("--forces", arguments->forces,
              "Contact-force law for the stiffness average: exponential (<f^1/3> = "
              "Gamma(4/3)), uniform (1), gamma:K (shape K > 0), or factor:S, a stiffness factor "
              "<f^1/3> in (0, 1] measured elsewhere (granmod fit-forces prints it)")
      .show_default();
  command
      .option("--bulk-bracket", arguments->bulk_bracket,
              "corrected (SPEC 4) or printed (the paper's eq. 5 with its sign error; "
              "negative bulk modulus, for checking the paper only)")
      .show_default();
  command.flag("--extrapolate", arguments->extrapolate,
               "Allow Z outside [4, 22/3] (and, with --brackets, outside the refit's data); each such row carries a "
               "warning");
  command.option("--brackets", arguments->brackets,
                 "Refit file of granmod fit-theory: adds its moduli (bulk_refit, shear_iso_refit), refused outside the "
                 "Z*, p0 and K_T/K_N of its data");
  command
      .option("--format", arguments->format,
              "table (for people), csv (header + rows, full precision) or json (one object "
              "per point; an array for several)")
      .show_default();
  command.takes_scene_file(arguments->scene_file);
  command.run = [arguments] { return run_predict(*arguments); };
  return command;
}

}  // namespace granmod::cli
