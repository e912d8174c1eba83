#pragma once
// Making the paper's initial states (SPEC 5, 8): a random gas compressed isotropically, under
// stress control, to p0 with the preparation friction mu_prep, to static equilibrium.
#include <cstdint>
#include <functional>
#include <string>

#include "granmod/dem/measure.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::dem {

struct EquilibriumTolerances {
  double pressure = 1e-3;    // |p - p0| / p0
  double deviatoric = 1e-3;  // q / p
  double unbalanced = 1e-4;  // largest net force (and torque / R) on the backbone / mean contact force
};

struct PreparationOptions {
  std::size_t particles = 1000;
  double pressure = 1e5;               // p0, Pa
  double preparation_friction = 0.0;   // mu_prep; 0 selects the frictionless law
  double initial_solid_fraction = 0.3;  // of the random gas
  std::uint64_t seed = 1;
  int threads = 1;
  GrainMaterial material;
  double radius = 1e-4;  // m (d = 0.2 mm)
  EquilibriumTolerances tolerances;
  std::uint64_t max_steps = 20'000'000;  // over the whole preparation
  /// FIRE's largest time step as a fraction of the stiffest contact's sqrt(m*/K_N), taken
  /// afresh for every relaxation (0.35 is a quarter to a half of the stability limit).
  double fire_max_step_fraction = 0.35;
};

/// A blow-up during preparation, with the last relaxed state before it.
class PreparationBlowUp : public BlowUp {
 public:
  PreparationBlowUp(const std::string& what, Scene last_good) : BlowUp(what), last_good_state(std::move(last_good)) {}
  Scene last_good_state;
};

struct PreparationProgress {
  const char* stage;  // "compress" or "servo"
  int outer_iteration;
  double pressure;
  double solid_fraction;
  double coordination;
  double unbalanced_force_ratio;
  std::uint64_t steps;
  double steps_per_second;
};

struct PreparationResult {
  Scene scene;  // the final state, contact springs included
  Measurement measurement;
  bool converged;
  int outer_iterations;
  std::uint64_t steps;
  std::uint64_t force_evaluations;
  double wall_seconds;
  std::string contact_law;  // the compile-time law used: "hertz" or "hertz-mindlin-coulomb"
};

/// A random non-overlapping gas of identical spheres in a cube (random sequential addition,
/// seeded). Throws granmod::InvalidArgument above solid fraction 0.45 (addition jams there).
Scene random_gas(std::size_t particles, double radius, double solid_fraction, std::uint64_t seed);

/// Throws granmod::InvalidArgument for bad options; throws BlowUp if the physics breaks down.
PreparationResult prepare_packing(const PreparationOptions& options,
                                  const std::function<void(const PreparationProgress&)>& progress = {});

}  // namespace granmod::dem
