#pragma once
// Making the paper's initial states (SPEC 5, 8): a random gas compressed isotropically, under
// stress control, to p0 with the preparation friction mu_prep, to static equilibrium.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "granmod/dem/measure.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::dem {

struct EquilibriumTolerances {
  double pressure = 1e-3;    // |p - p0| / p0
  double deviatoric = 1e-3;  // q / p
  double unbalanced = 1e-4;  // largest net force (and torque / R) on the backbone / mean contact force
};

/// The fewest spheres prepare_packing takes: with fewer, the periodic cube of a packing as dense
/// as spheres can be (phi = 0.74) is narrower than twice the neighbour cutoff 2R + skin.
inline constexpr std::size_t smallest_packing = 14;

struct PreparationOptions {
  std::size_t particles = 1000;
  double pressure = 1e5;                // p0, Pa
  double preparation_friction = 0.0;    // mu_prep; 0 selects the frictionless law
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
  /// Stage 2's budget: affine steps of the servo to p0 (with friction), and as many stretches
  /// of up to stress_controlled_stretch steps of each stress-controlled relaxation
  /// (frictionless, under 10 p0 and under p0; with friction after a servo that fell short).
  /// PreparationResult::outer_iterations counts the servo's steps and the stretches under p0.
  int max_servo_iterations = 200;
  /// Time steps in one stretch of a stress-controlled relaxation: each ends with a progress
  /// report and a possible checkpoint, and restarts FIRE.
  std::uint64_t stress_controlled_stretch = 20000;
  /// A packing to start from instead of the gas: brought from its pressure to p0 as a
  /// laboratory compresses a sample further (its particles, cell and springs kept, its friction
  /// replaced by mu_prep, its velocities zeroed): frictionless by the cell relaxed under p0,
  /// with friction by the servo. particles must equal its count; initial_solid_fraction and seed
  /// are then not used. Not with checkpoints.
  std::optional<Scene> start;
  std::string start_source;  // where `start` came from (a file name), for the provenance
};

/// The largest p0 prepare_packing accepts: where Hertz contacts carrying the mean force of a
/// Z = 6, phi = 0.64 packing (SPEC 3) overlap by this share of the blow-up limit
/// (EngineOptions' overlap_limit_fraction of R_i + R_j). A packing's largest contact forces are
/// several times its mean: a frictionless 10,000-sphere packing blew up on its way to p0 at
/// a share of 0.4 (its largest overlap 3.1 times the mean). Glass, d = 0.2 mm: 4.128e7 Pa.
/// (Hertz contacts are a poor model of glass long before; that is a physical choice, this a
/// numerical limit.)
inline constexpr double largest_mean_overlap_share = 0.25;
double largest_preparation_pressure(const PreparationOptions& options);

/// A blow-up during preparation, with the last relaxed state before it.
class PreparationBlowUp : public BlowUp {
 public:
  PreparationBlowUp(const std::string& what, Scene last_good) : BlowUp(what), last_good_state(std::move(last_good)) {}
  Scene last_good_state;
};

struct PreparationProgress {
  const char* stage;  // "compress", "servo" or "stress" (stress-controlled relaxation)
  int outer_iteration;
  double pressure;
  double solid_fraction;
  double coordination;
  double unbalanced_force_ratio;
  std::uint64_t steps;
  double steps_per_second;
};

/// Checkpoints of a preparation: its whole state (the engine's, state_stream.hpp, and the
/// stage's) handed to `save` every so often, to resume from after a kill. They are taken
/// between relaxations (a relaxation runs up to 200,000 steps, a stretch of the stress-
/// controlled one stress_controlled_stretch), at the first such point after `every_steps`
/// steps or `every_seconds` seconds since the last one. A preparation resumed from one ends
/// bit for bit where the uninterrupted one does, with any thread count.
struct PreparationCheckpoints {
  std::uint64_t every_steps = 0;                       // 0: not by steps
  double every_seconds = 0.0;                          // 0: not by time
  std::function<void(const std::string& state)> save;  // none: no checkpoints
  /// A checkpoint of a preparation with the same options (threads aside) to continue from;
  /// empty: from the start. `resume_source` names it in errors.
  std::string resume_from;
  std::string resume_source = "checkpoint";
};

/// Throws granmod::InvalidArgument naming `source` and the first option that differs when the
/// checkpoint `state` was not made by a preparation with `options` (threads aside), or is not a
/// checkpoint of this build at all. Returns the step it was taken at.
std::uint64_t check_checkpoint(const std::string& state, const std::string& source, const PreparationOptions& options);

struct PreparationResult {
  Scene scene;  // the final state, contact springs included
  Measurement measurement;
  bool converged;
  int outer_iterations;
  std::uint64_t steps;
  std::uint64_t force_evaluations;
  double wall_seconds;
  std::string contact_law;            // the compile-time law used: "hertz" or "hertz-mindlin-coulomb"
  std::uint64_t resumed_at_step = 0;  // the checkpoint's step when resumed from one, else 0
};

/// A random non-overlapping gas of identical spheres in a cube (random sequential addition,
/// seeded). Throws granmod::InvalidArgument above solid fraction 0.45 (addition jams there).
Scene random_gas(std::size_t particles, double radius, double solid_fraction, std::uint64_t seed);

/// Throws granmod::InvalidArgument for bad options (p0 above largest_preparation_pressure
/// among them); throws BlowUp if the physics breaks down.
PreparationResult prepare_packing(const PreparationOptions& options,
                                  const std::function<void(const PreparationProgress&)>& progress = {},
                                  const PreparationCheckpoints& checkpoints = {});

}  // namespace granmod::dem
