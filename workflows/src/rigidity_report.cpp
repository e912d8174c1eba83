#include "granmod/workflows/rigidity_report.hpp"

#include <cmath>

namespace granmod::workflows {

using nlohmann::ordered_json;

ordered_json rigidity_counts_json(const dem::RigidityCounts& c) {
  return {{"particles", c.particles},
          {"contacts", c.contacts},
          {"sliding_contacts", c.sliding_contacts},
          {"z", c.z},
          {"degrees_of_freedom", c.degrees_of_freedom},
          {"constraints", c.constraints},
          {"rank", c.rank},
          {"mechanisms", c.mechanisms},
          {"self_stresses", c.self_stresses},
          {"maxwell_count", c.maxwell_count},
          {"rank_tolerance", c.tolerance_used},
          // JSON has no infinity: a network with no constraint has no pivot.
          {"smallest_pivot", std::isfinite(c.smallest_pivot) ? ordered_json(c.smallest_pivot) : ordered_json(nullptr)}};
}

ordered_json rigidity_json(const dem::RigidityReport& r) {
  const auto& m = r.mechanism_classes;
  return {{"law", to_string(r.law)},
          {"sliding_rule", r.sliding_rule},
          {"whole", rigidity_counts_json(r.whole)},
          {"backbone", rigidity_counts_json(r.backbone)},
          {"mechanisms_by_class",
           {{"on_rattlers", m.on_rattlers},
            {"rollers", m.rollers},
            {"other_single_particle", m.other_single_particle},
            {"extended", m.extended}}},
          {"isostatic_z", r.isostatic_z},
          {"seconds", r.seconds}};
}

}  // namespace granmod::workflows
