#pragma once
// The use case behind `granmod modes` and granmod.modes(): a packing's kinematic condition under
// each reading asked for (the rigidity counts, the lowest modes, the density of states), and the
// one JSON document both front ends give.
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "granmod/dem/contact_record.hpp"
#include "granmod/dem/density_of_states.hpp"
#include "granmod/dem/modes.hpp"
#include "granmod/dem/rigidity.hpp"

namespace granmod::workflows {

struct ModesRequest {
  std::vector<dem::ConstraintLaw> laws = {dem::ConstraintLaw::frictionless, dem::ConstraintLaw::no_slip};
  dem::RigidityOptions rigidity;
  dem::ModesOptions modes;  // count 0: no modes
  std::optional<dem::DensityOfStatesOptions> density;
};

struct ReadingAnalysis {
  dem::RigidityReport rigidity;
  /// Absent where modes were not asked for, or where the reading leaves no backbone (a frictional
  /// packing read frictionless: every particle rattles).
  std::optional<dem::ModesReport> modes;
  std::optional<dem::DensityOfStates> density;
};

struct ModesAnalysis {
  dem::MeasuredScene state;  // the scene as measured: the modes' shapes follow its particles
  std::vector<ReadingAnalysis> readings;
};

/// The laws in the request's `modes.law` and `rigidity.law` are set per reading; the density of
/// states reuses the modes' Lanczos shift where both have the same `tangential_turning`. Throws
/// granmod::InvalidArgument as the dem/ functions do.
ModesAnalysis analyse_modes(const dem::Scene& scene, ModesRequest request);

/// {"readings": [{law, sliding_rule, whole, backbone, mechanisms_by_class, isostatic_z, seconds,
/// modes, density_of_states}, ...]}; the callers add their own "parameters".
nlohmann::ordered_json modes_analysis_json(const ModesAnalysis& analysis);

/// The kinematic columns of `sweep --modes` and `probe --ladder --modes` (data/paper/modes.csv's):
/// the no-slip reading's backbone particles, mechanisms (per particle, rollers, extended),
/// self-stresses per particle, sliding contacts, the generalised isostatic Z and Z* above it,
/// the negative count and the lowest omega^2 over the mean diagonal of the 20 lowest modes, the
/// boson peak omega* with the tangential turning (rad/s, and over the mean diagonal's square
/// root; null where unresolved), and the frictionless reading's backbone mechanisms (null
/// without a backbone).
nlohmann::ordered_json kinematic_columns(const dem::Scene& scene, int threads);

}  // namespace granmod::workflows
