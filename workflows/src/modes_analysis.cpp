#include "granmod/workflows/modes_analysis.hpp"

#include <algorithm>
#include <cmath>

#include "granmod/dem/measure.hpp"
#include "granmod/workflows/modes_report.hpp"

namespace granmod::workflows {

using nlohmann::ordered_json;

ModesAnalysis analyse_modes(const dem::Scene& scene, ModesRequest request) {
  ModesAnalysis analysis;
  analysis.state = dem::measure_scene(scene);
  for (const auto law : request.laws) {
    request.rigidity.law = request.modes.law = law;
    ReadingAnalysis reading;
    reading.rigidity = dem::rigidity(analysis.state, request.rigidity);
    const bool backbone = reading.rigidity.backbone.contacts > 0;
    if (request.modes.count > 0 && backbone) reading.modes = dem::soft_modes(analysis.state.scene, request.modes);
    if (request.density && backbone) {
      request.density->law = law;
      // The modes' Lanczos shift bounds this reading's spectrum where the two share the
      // turning: its factor is not tried again.
      const bool same_matrix = request.density->tangential_turning == request.modes.tangential_turning;
      request.density->proven_lower_bound = reading.modes && same_matrix ? std::min(reading.modes->shift, 0.0) : 0.0;
      reading.density = dem::density_of_states(analysis.state.scene, *request.density);
    }
    analysis.readings.push_back(std::move(reading));
  }
  return analysis;
}

ordered_json modes_analysis_json(const ModesAnalysis& analysis) {
  ordered_json readings = ordered_json::array();
  for (const auto& r : analysis.readings) {
    ordered_json one = rigidity_json(r.rigidity);
    one["modes"] = r.modes ? modes_json(*r.modes) : ordered_json(nullptr);
    one["density_of_states"] = r.density ? density_of_states_json(*r.density) : ordered_json(nullptr);
    readings.push_back(std::move(one));
  }
  return {{"readings", readings}};
}

// The columns data/paper/modes.csv holds (docs/modes.md): the no-slip reading's backbone
// counts, its mechanisms by class, the generalised isostatic Z, the 20 lowest modes' negative
// count and lowest omega^2 (over the mean diagonal), the boson peak omega* of its density of
// states with the tangential forces' turning (which leaves the rollers neutral: without it their
// negative modes push the expansion's edge, and its resolution, up to omega ~ 1e6 rad/s at
// mu_prep 1), also over the typical frequency (the modes' mean diagonal's square root), and the
// frictionless reading's mechanisms.
ordered_json kinematic_columns(const dem::Scene& scene, int threads) {
  // The frictionless reading gives its backbone's mechanisms alone: neither modes nor density.
  ModesRequest frictionless;
  frictionless.laws = {dem::ConstraintLaw::frictionless};
  frictionless.modes.count = 0;
  const dem::RigidityCounts f = analyse_modes(scene, frictionless).readings.front().rigidity.backbone;
  ordered_json columns;
  columns["frictionless_backbone_mechanisms"] = f.particles ? ordered_json(f.mechanisms) : ordered_json(nullptr);
  ModesRequest request;
  request.laws = {dem::ConstraintLaw::no_slip};
  request.modes.count = 20;
  request.modes.threads = threads;
  request.density = dem::DensityOfStatesOptions{};
  request.density->threads = threads;
  request.density->tangential_turning = true;
  const ModesAnalysis analysis = analyse_modes(scene, request);
  const ReadingAnalysis& reading = analysis.readings.front();
  const dem::RigidityCounts& b = reading.rigidity.backbone;
  const double particles = static_cast<double>(b.particles);
  columns["backbone_particles"] = b.particles;
  columns["mechanisms"] = b.mechanisms;
  columns["mechanisms_per_particle"] = static_cast<double>(b.mechanisms) / particles;
  columns["rollers"] = reading.rigidity.mechanism_classes.rollers;
  columns["extended"] = reading.rigidity.mechanism_classes.extended;
  columns["self_stresses_per_particle"] = static_cast<double>(b.self_stresses) / particles;
  columns["sliding_contacts"] = b.sliding_contacts;
  columns["isostatic_z"] = reading.rigidity.isostatic_z;
  columns["z_above_isostatic"] = b.z - reading.rigidity.isostatic_z;
  const bool has_modes = reading.modes && !reading.modes->modes.empty();
  columns["negative_modes_of_20"] = has_modes ? ordered_json(reading.modes->negative) : ordered_json(nullptr);
  columns["lowest_omega2_over_mean_diagonal"] =
      has_modes ? ordered_json(reading.modes->modes.front().eigenvalue / reading.modes->mean_diagonal)
                : ordered_json(nullptr);
  const bool has_peak = has_modes && reading.density && std::isfinite(reading.density->omega_star);
  columns["omega_star_rad_per_s"] = has_peak ? ordered_json(reading.density->omega_star) : ordered_json(nullptr);
  columns["omega_star_reduced"] =
      has_peak ? ordered_json(reading.density->omega_star / std::sqrt(reading.modes->mean_diagonal))
               : ordered_json(nullptr);
  return columns;
}

}  // namespace granmod::workflows
