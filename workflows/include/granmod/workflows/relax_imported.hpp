#pragma once
// What `granmod import` does with a state another code made, once it is a scene: measure it as
// read under granmod's law and, if asked, bring it to static balance (FIRE at its cell, or to a
// pressure p0 by relax_to_equilibrium: the enthalpy minimiser frictionless, FIRE with the cell
// under the stress with friction), with how far that moved the spheres.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "granmod/dem/contact_model.hpp"
#include "granmod/dem/contact_record.hpp"
#include "granmod/dem/measurement.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::workflows {

struct RelaxRequest {
  bool relax = false;              // at the scene's cell
  std::optional<double> pressure;  // p0, Pa: relaxed with the cell under it (implies relax)
  double tolerance = 1e-4;         // balance: largest net force (and torque / R) / mean contact force
  std::uint64_t max_steps = 2000000;
  int threads = 1;
};

/// How the state was brought to balance.
struct Relaxation {
  std::string kind;                // "fixed cell", "stress-controlled, to p0" or "enthalpy minimised under p0"
  std::optional<double> pressure;  // Pa
  double tolerance;
  std::uint64_t steps;  // FIRE's steps, or the minimiser's force evaluations
  bool converged;
  double wall_seconds;
  double largest_displacement, rms_displacement;  // m, less the cell's affine change
  double volume_ratio;                            // after / before
};

struct RelaxedImport {
  dem::ContactLaw law;  // the scene's friction's (law_for_friction)
  dem::Measurement as_read;
  bool balanced_as_read;
  std::optional<Relaxation> relaxation;
  std::optional<dem::Measurement> relaxed;
  dem::MeasuredScene state;  // the state to write: the relaxed one where relaxed
};

/// The most a relaxation under a pressure may ask of these spheres (`mean_sphere`: the grains'
/// material with the packing's mean diameter): pack's bound, above which the mean overlap nears
/// the engine's blow-up limit (dem::largest_preparation_pressure).
double largest_relaxation_pressure(const theory::Material& mean_sphere);

/// Throws std::runtime_error "blow-up while relaxing: ..." when the relaxation blows up.
RelaxedImport relax_imported(const dem::Scene& scene, const RelaxRequest& request);

/// The relaxation as `import --format json` reports it ("relaxation").
nlohmann::ordered_json to_json(const Relaxation& relaxation);

}  // namespace granmod::workflows
