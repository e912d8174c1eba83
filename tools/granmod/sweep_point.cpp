#include "sweep_point.hpp"

#include <chrono>
#include <iostream>
#include <numbers>

#include "granmod/base/errors.hpp"
#include "granmod/dem/ladder.hpp"
#include "granmod/dem/materials.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/workflows/make_packing.hpp"
#include "granmod/workflows/modes_analysis.hpp"
#include "granmod/workflows/probe_reports.hpp"
#include "preparation_progress.hpp"

namespace granmod::cli {

using nlohmann::ordered_json;
using namespace granmod::dem;

bool SweepScene::is_default() const {
  return preset_name_of(material) == "glass" && sizes.kind == SizeKind::identical &&
         sizes.mean_diameter == SizeDistribution{}.mean_diameter;
}

ordered_json SweepScene::to_json() const {
  return {{"material", workflows::material_json(material)}, {"sizes", workflows::sizes_json(sizes)}};
}

PreparationOptions point_preparation(const PointKey& key, std::size_t particles, int threads, const SweepScene& scene) {
  PreparationOptions preparation;
  preparation.material = scene.material;
  preparation.sizes = scene.sizes;
  preparation.particles = particles;
  preparation.pressure = key.pressure;
  preparation.preparation_friction = key.friction;
  preparation.seed = key.seed;
  preparation.threads = threads;
  return preparation;
}

namespace {

double ratio(double measured, double predicted) { return measured / predicted; }

// The point's row of sweep.csv: its packing, its probes and the theory for its own Z*, phi and p.
ordered_json point_row(const PointKey& key, std::size_t particles, const PackingTheory& theory,
                       const ProbeResult& volume, const ProbeResult& shear) {
  const Measurement& m = theory.measurement;
  const double bulk = volume.modulus, shear_12 = shear.modulus;  // C66: the simple-shear probe
  const auto& as = theory.exponential.average_strain;
  const auto& fl_exp = theory.exponential.fluctuation;
  const auto& fl_measured = theory.measured.fluctuation;
  // The paper's normalisation, phi K_N / (pi d), with the exponential <K_N> and the phi that
  // goes with Z* (SPEC 3), times the size factor for unequal spheres: the theory curves are
  // then functions of Z alone.
  const double scale = theory.exponential.modulus_scale;
  ordered_json row = {
      {"mu_prep", key.friction},
      {"p0_Pa", key.pressure},
      {"seed", key.seed},
      {"n", particles},
      {"converged",
       volume.forward.converged && volume.backward.converged && shear.forward.converged && shear.backward.converged},
      {"phi", m.solid_fraction},
      {"Z", m.coordination.z},
      {"Z_star", m.coordination.z_star},
      {"rattler_fraction", m.coordination.rattler_fraction},
      {"rattler_volume_fraction", theory.rattler_volume_fraction},
      {"pressure_Pa", m.pressure},
      {"bulk_Pa", bulk},
      {"shear_12_Pa", shear_12},
      {"bulk_as_Pa", as.bulk},
      {"shear_iso_as_Pa", as.shear},
      {"bulk_fl_exp_Pa", fl_exp.bulk},
      {"shear_iso_fl_exp_Pa", fl_exp.shear},
      {"bulk_fl_measured_Pa", fl_measured.bulk},
      {"shear_iso_fl_measured_Pa", fl_measured.shear},
      {"bulk_over_as", ratio(bulk, as.bulk)},
      {"shear_12_over_as", ratio(shear_12, as.shear)},
      {"bulk_over_fl_exp", ratio(bulk, fl_exp.bulk)},
      {"shear_12_over_fl_exp", ratio(shear_12, fl_exp.shear)},
      {"bulk_over_fl_measured", ratio(bulk, fl_measured.bulk)},
      {"shear_12_over_fl_measured", ratio(shear_12, fl_measured.shear)},
      {"modulus_scale_Pa", scale},
      {"stiffness_ratio", theory.exponential.tangential_stiffness / theory.exponential.normal_stiffness},
      {"sample_stiffness_factor", theory.sample_stiffness_factor},
      {"fitted_family", workflows::fitted_family_name(theory)},
      {"zeta_volume", volume.irreversibility.zeta.mean_ratio},
      {"zeta_volume_sums", volume.irreversibility.zeta.ratio_of_sums},
      {"chi_volume", volume.irreversibility.chi.mean_ratio},
      {"chi_volume_sums", volume.irreversibility.chi.ratio_of_sums},
      {"zeta_shear", shear.irreversibility.zeta.mean_ratio},
      {"zeta_shear_sums", shear.irreversibility.zeta.ratio_of_sums},
      {"chi_shear", shear.irreversibility.chi.mean_ratio},
      {"chi_shear_sums", shear.irreversibility.chi.ratio_of_sums},
      {"gained_volume", volume.irreversibility.gained},
      {"lost_volume", volume.irreversibility.lost},
      {"gained_shear", shear.irreversibility.gained},
      {"lost_shear", shear.irreversibility.lost},
      {"strain_volume", volume.strain},
      {"strain_shear", shear.strain}};
  return row;
}

// The ladder's rungs as the point file keeps them; a ladder that cannot run at all (no contacts
// between non-rattlers, say) leaves the point standing, with its error in the row.
ordered_json ladder_rungs(const Scene& scene, double tolerance, int threads, ordered_json& row) {
  ordered_json rungs = ordered_json::array();
  LadderOptions options;
  options.probe.unbalanced_tolerance = tolerance;
  options.probe.threads = threads;
  options.linear.threads = threads;
  try {
    const Ladder ladder = run_ladder(scene, options);
    for (const auto& r : ladder.rungs) {
      rungs.push_back({{"model", to_string(r.model)},
                       {"bulk", r.bulk},
                       {"shear_iso", r.shear},
                       {"seconds", r.seconds},
                       {"bulk_error", r.bulk_error},
                       {"shear_iso_error", r.shear_error}});
      if (!r.failure.empty()) row["ladder_error"] = r.failure;
    }
  } catch (const granmod::InvalidArgument& error) {
    row["ladder_error"] = error.what();
  }
  return rungs;
}

ordered_json renamed(const ordered_json& object, std::initializer_list<std::pair<const char*, const char*>> names) {
  ordered_json out = ordered_json::object();
  for (const auto& [key, value] : object.items()) {
    std::string name = key;
    for (const auto& [old_name, new_name] : names) {
      if (key == old_name) name = new_name;
    }
    out[name] = value;
  }
  return out;
}

}  // namespace

ordered_json with_current_names(ordered_json point) {
  if (point.contains("row") && point["row"].is_object()) {
    point["row"] = renamed(point["row"], {{"p0", "p0_Pa"},
                                          {"pressure", "pressure_Pa"},
                                          {"theta", "bulk_Pa"},
                                          {"g", "shear_12_Pa"},
                                          {"theta_as", "bulk_as_Pa"},
                                          {"g_as", "shear_iso_as_Pa"},
                                          {"theta_fl_exp", "bulk_fl_exp_Pa"},
                                          {"g_fl_exp", "shear_iso_fl_exp_Pa"},
                                          {"theta_fl_measured", "bulk_fl_measured_Pa"},
                                          {"g_fl_measured", "shear_iso_fl_measured_Pa"},
                                          {"theta_over_as", "bulk_over_as"},
                                          {"g_over_as", "shear_12_over_as"},
                                          {"theta_over_fl_exp", "bulk_over_fl_exp"},
                                          {"g_over_fl_exp", "shear_12_over_fl_exp"},
                                          {"theta_over_fl_measured", "bulk_over_fl_measured"},
                                          {"g_over_fl_measured", "shear_12_over_fl_measured"},
                                          {"modulus_scale", "modulus_scale_Pa"}});
  }
  if (point.contains("ladder") && point["ladder"].is_array()) {
    for (auto& rung : point["ladder"]) {
      if (rung.is_object()) rung = renamed(rung, {{"shear", "shear_iso"}, {"shear_error", "shear_iso_error"}});
    }
  }
  return point;
}

ordered_json compute_point(const PointKey& key, std::size_t particles, const SweepScene& scene,
                           const PointMeasures& measures, const std::string& packing_path, bool show_progress,
                           const PointStart& from) {
  const double tolerance = measures.tolerance;
  const int threads = measures.threads;
  const auto start = std::chrono::steady_clock::now();
  PreparationOptions preparation = point_preparation(key, particles, threads, scene);
  if (from.packing) {
    preparation.start = *from.packing;
    preparation.start_source = from.file;
  }
  const PreparationResult packing = prepare_packing(preparation, preparation_progress(show_progress, "  "));
  if (show_progress) std::cerr << '\n';
  if (!packing_path.empty()) {
    write_packing(packing_path, measure_scene(packing.scene),
                  ordered_json{{"command", "sweep"},
                               {"point", key.name()},
                               {"protocol", from.name()},
                               {"converged", packing.converged},
                               {"parameters", workflows::preparation_parameters_json(preparation)}}
                      .dump());
  }
  const double preparation_seconds = seconds_since(start);

  ProbeOptions probe;
  probe.unbalanced_tolerance = tolerance;
  probe.threads = threads;
  const auto probe_start = std::chrono::steady_clock::now();
  const ProbeResult volume = run_probe(packing.scene, probe);
  probe.mode = ProbeMode::shear;
  const ProbeResult shear = run_probe(packing.scene, probe);
  const double probe_seconds = seconds_since(probe_start);

  ordered_json row = point_row(key, particles, packing_theory(packing.scene), volume, shear);
  row["converged"] = packing.converged && row["converged"].get<bool>();
  row["protocol"] = from.name();
  row["preparation_steps"] = packing.steps;
  row["preparation_seconds"] = preparation_seconds;
  row["probe_seconds"] = probe_seconds;
  ordered_json rungs = ordered_json::array();
  const auto ladder_start = std::chrono::steady_clock::now();
  if (measures.ladder) rungs = ladder_rungs(packing.scene, tolerance, threads, row);
  row["ladder_seconds"] = measures.ladder ? seconds_since(ladder_start) : 0.0;
  if (measures.modes) {
    const auto modes_start = std::chrono::steady_clock::now();
    row.update(workflows::kinematic_columns(packing.scene, threads));
    row["modes_seconds"] = seconds_since(modes_start);
  }
  row["point_seconds"] = seconds_since(start);
  return {{"row", row}, {"ladder", rungs}};
}

}  // namespace granmod::cli
