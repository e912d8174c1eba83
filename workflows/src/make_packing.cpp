#include "granmod/workflows/make_packing.hpp"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/base/fnv1a.hpp"
#include "granmod/dem/enthalpy_minimiser.hpp"
#include "granmod/dem/materials.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/relax.hpp"
#include "granmod/io/atomic_file.hpp"

namespace granmod::workflows {

using nlohmann::ordered_json;
using namespace granmod::dem;

ordered_json measurement_json(const Measurement& m) {
  return {{"phi", m.solid_fraction},
          {"Z", m.coordination.z},
          {"Z_star", m.coordination.z_star},
          {"rattler_fraction", m.coordination.rattler_fraction},
          {"pressure", m.pressure},
          {"deviatoric_over_p", m.deviatoric_over_p},
          {"unbalanced_force_ratio", m.unbalanced_force_ratio},
          {"unbalanced_torque_ratio", m.unbalanced_torque_ratio},
          {"rattler_unbalanced_force_ratio", m.rattler_unbalanced_ratio},
          {"kinetic_pressure", m.kinetic_stress.trace() / 3},
          {"contacts", m.contacts}};
}

ordered_json spring_report_json(const interop::SpringReport& report) {
  return {{"entries", report.entries},
          {"touching", report.touching},
          {"not_touching", report.not_touching},
          {"duplicates", report.duplicates},
          {"springs", report.springs},
          {"beyond_coulomb", report.beyond_coulomb},
          {"largest_normal_force_difference", report.largest_normal_force_difference}};
}

ordered_json sizes_json(const SizeDistribution& sizes) {
  ordered_json out = {{"kind", to_string(sizes.kind)}, {"mean_diameter", mean_diameter(sizes)}};
  switch (sizes.kind) {
    case SizeKind::two:
      out["size_ratio"] = sizes.size_ratio;
      out["large_fraction"] = sizes.large_fraction;
      out["small_diameter"] = small_diameter(sizes);
      break;
    case SizeKind::uniform:
      out["width"] = sizes.width;
      break;
    case SizeKind::lognormal:
      out["width"] = sizes.width;
      out["truncation"] = sizes.truncation;
      break;
    case SizeKind::listed: {
      // Which radii, so that a sweep's settings tell two files of radii apart (in any order: the
      // gas takes them largest first).
      std::vector<double> r = sizes.listed_radii;
      std::sort(r.begin(), r.end(), std::greater<>());
      out["radii"] = r.size();
      char checksum[17];
      std::snprintf(checksum, sizeof checksum, "%016llx",
                    static_cast<unsigned long long>(
                        fnv1a(std::string_view(reinterpret_cast<const char*>(r.data()), r.size() * sizeof(double)))));
      out["radii_fnv1a"] = checksum;
      break;
    }
    case SizeKind::identical:
      break;
  }
  out["smallest_diameter"] = smallest_diameter(sizes);
  out["largest_diameter"] = largest_diameter(sizes);
  return out;
}

ordered_json material_json(const GrainMaterial& material) {
  const auto preset = preset_name_of(material);
  return {{"name", preset ? *preset : "custom"},
          {"shear_modulus", material.elastic.shear_modulus()},
          {"poisson", material.elastic.poisson_ratio()},
          {"density", material.density}};
}

ordered_json preparation_parameters_json(const PreparationOptions& options) {
  const bool frictionless = options.preparation_friction == 0.0;
  const std::string fire_relaxation =
      "FIRE (Bitzek et al. 2006), max step " + format_number(options.fire_max_step_fraction) + " sqrt(m*/K_N)";
  const std::string frictionless_relaxation =
      "L-BFGS on the enthalpy U + p0 V over particles and cell (enthalpy_minimiser.hpp), memory " +
      std::to_string(EnthalpyMinimiserOptions{}.memory) + ", steps capped at " +
      format_number(minimiser_step_in_overlaps) +
      " mean overlaps at the stage's pressure and to a third of the room left below 0.9 of the blow-up limit";
  ordered_json parameters = {
      {"n", options.particles},
      {"p0", options.pressure},
      {"mu_prep", options.preparation_friction},
      {"phi0", options.initial_solid_fraction},
      {"seed", options.seed},
      {"threads", options.threads},
      {"material", material_json(options.material)},
      {"sizes", sizes_json(options.sizes)},
      {"pressure_tolerance", options.tolerances.pressure},
      {"deviatoric_tolerance", options.tolerances.deviatoric},
      {"unbalanced_tolerance", options.tolerances.unbalanced},
      {"max_steps", options.max_steps},
      {"max_servo_iterations", options.max_servo_iterations},
      {"stress_controlled_stretch", options.stress_controlled_stretch},
      {"relaxation", frictionless ? frictionless_relaxation : fire_relaxation},
      {"mass_scaling", 1.0},
      {"relaxation_masses", relaxes_with_equal_masses(options)
                                ? "equal: every sphere the mean sphere's mass in the relaxations (unequal sizes)"
                                : "the spheres' own"},
      {"time_scaling",
       frictionless ? "none: frictionless, the enthalpy minimised with the cell under 8.26 MPa, then in steps of at "
                      "most a factor 20 to 10 p0, then under p0"
                    : "none: quasi-static affine steps, each relaxed by FIRE (where the servo falls short FIRE "
                      "with the cell relaxed under p0, the cell's inertia " +
                          format_number(cell_inertia_share) + " x the particles' mass)"},
      {"granmod_version", GRANMOD_VERSION}};
  if (options.start) {
    // n, phi0 and seed are then the start's, not the gas's.
    parameters.erase("phi0");
    parameters.erase("seed");
    parameters.erase("sizes");  // the start's
    parameters["from"] = options.start_source;
  }
  if (!options.scene_source.empty()) parameters["scene_file"] = options.scene_source;
  return parameters;
}

ordered_json to_json(const MadePacking& made) {
  const PreparationResult& result = made.result;
  ordered_json summary = measurement_json(result.measurement);
  summary["converged"] = result.converged;
  summary["outer_iterations"] = result.outer_iterations;
  summary["steps"] = result.steps;
  summary["force_evaluations"] = result.force_evaluations;
  summary["wall_seconds"] = result.wall_seconds;
  summary["resumed_at_step"] = result.resumed_at_step;
  if (made.seed) summary["seed"] = *made.seed;
  summary["contact_law"] = to_string(result.contact_law);
  summary["parameters"] = made.parameters;
  return summary;
}

std::string provenance_json(const MadePacking& made) {
  return ordered_json{{"command", "pack"}, {"result", to_json(made)}}.dump();
}

MadePacking make_packing(const PreparationOptions& options, const std::string& out,
                         const std::function<void(const PreparationProgress&)>& progress,
                         const PreparationCheckpoints& checkpoints) {
  MadePacking made;
  made.parameters = preparation_parameters_json(options);
  if (!options.start) made.seed = options.seed;
  try {
    made.result = prepare_packing(options, progress, checkpoints);
  } catch (const PreparationBlowUp& error) {
    if (out.empty()) throw std::runtime_error(std::string("blow-up: ") + error.what());
    const std::string saved = out + ".last-good.json";
    write_packing(saved, measure_scene(error.last_good_state),
                  ordered_json{{"command", "pack"}, {"parameters", made.parameters}, {"blow_up", error.what()}}.dump());
    throw std::runtime_error(std::string("blow-up: ") + error.what() + "; last good state saved to " + saved);
  }
  made.file_text = packing_text(measure_scene(made.result.scene), provenance_json(made));
  if (!out.empty()) io::write_file_atomically(out, made.file_text);
  return made;
}

}  // namespace granmod::workflows
