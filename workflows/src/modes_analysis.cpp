#include "granmod/workflows/modes_analysis.hpp"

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
      reading.density = dem::density_of_states(analysis.state.scene, *request.density);
    }
    analysis.readings.push_back(std::move(reading));
  }
  return analysis;
}

ordered_json density_of_states_json(const dem::DensityOfStates& d) {
  return {{"method", d.method},
          {"degrees_of_freedom", d.degrees_of_freedom},
          {"omega_max_rad_per_s", d.omega_max},
          {"omega_resolution_rad_per_s", d.omega_resolution},
          {"omega_star_rad_per_s", std::isfinite(d.omega_star) ? ordered_json(d.omega_star) : ordered_json(nullptr)},
          {"negative_fraction", d.negative_fraction >= 0 ? ordered_json(d.negative_fraction) : ordered_json(nullptr)},
          {"matrix_products", d.matrix_products},
          {"seconds", d.seconds},
          {"omega_rad_per_s", d.omega},
          {"density_s_per_rad", d.density},
          {"density_over_omega2_s3_per_rad3", d.density_over_omega2}};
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

}  // namespace granmod::workflows
