#pragma once
// The JSON documents of `granmod modes` (and the Python module): the rigidity counts, the
// soft modes and the density of states, the same keys in both front ends.
#include <nlohmann/json.hpp>

#include "granmod/dem/density_of_states.hpp"
#include "granmod/dem/modes.hpp"
#include "granmod/dem/rigidity.hpp"

namespace granmod::workflows {

nlohmann::ordered_json rigidity_counts_json(const dem::RigidityCounts& counts);
/// The law, the sliding rule, the whole packing's and the backbone's counts, the mechanisms by
/// class and the isostatic Z; the callers add their own "parameters".
nlohmann::ordered_json rigidity_json(const dem::RigidityReport& report);
/// The solver, its costs and counts, and each mode's omega^2, omega, participation ratio and the
/// particle that carries most of it (the shapes are left to the VTK and Python outputs).
nlohmann::ordered_json modes_json(const dem::ModesReport& report);
/// The method, its resolution, omega* (null where unresolved) and the bins as arrays.
nlohmann::ordered_json density_of_states_json(const dem::DensityOfStates& density);

}  // namespace granmod::workflows
