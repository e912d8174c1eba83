#include "granmod/workflows/modes_analysis.hpp"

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
