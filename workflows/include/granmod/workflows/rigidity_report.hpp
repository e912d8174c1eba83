#pragma once
// The JSON document of the rigidity counts (`granmod modes`, the Python module): one object per
// constraint law, the same keys in both front ends.
#include <nlohmann/json.hpp>

#include "granmod/dem/rigidity.hpp"

namespace granmod::workflows {

nlohmann::ordered_json rigidity_counts_json(const dem::RigidityCounts& counts);
/// The law, the sliding rule, the whole packing's and the backbone's counts, the mechanisms by
/// class and the isostatic Z; the callers add their own "parameters".
nlohmann::ordered_json rigidity_json(const dem::RigidityReport& report);

}  // namespace granmod::workflows
