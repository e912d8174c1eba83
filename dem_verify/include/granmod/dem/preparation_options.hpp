#pragma once
// What a preparation (prepare.hpp) is asked for, with its ranges checked in one place: the
// command line (`pack`, `sweep`), the Python module's pack() and prepare_packing itself all
// validate through validate_preparation_options, and the defaults here are theirs.
#include <cstdint>
#include <optional>
#include <string>

#include "granmod/base/errors.hpp"
#include "granmod/dem/equilibrium.hpp"
#include "granmod/dem/scene.hpp"
#include "granmod/dem/sizes.hpp"

namespace granmod::dem {

/// The fewest spheres prepare_packing takes: with fewer, the periodic cube of a packing as dense
/// as spheres can be (phi = 0.74) is narrower than twice the neighbour cutoff 2R + skin.
inline constexpr std::size_t smallest_packing = 14;
inline constexpr std::size_t largest_packing = 100'000'000;
/// The fewest spheres of these sizes whose densest cube (phi = 0.74) is wider than twice the
/// largest pair's neighbour cutoff (d_max + skin, the skin 0.05 of the mean diameter):
/// smallest_packing for identical spheres.
std::size_t smallest_packing_of(const SizeDistribution& sizes);

struct PreparationOptions {
  std::size_t particles = 1000;
  double pressure = 1e5;                // p0, Pa
  double preparation_friction = 0.0;    // mu_prep; 0 selects the frictionless law
  double initial_solid_fraction = 0.3;  // of the random gas
  std::uint64_t seed = 1;
  int threads = 1;
  /// The grains' elastic constants and density (materials.hpp); the diameter in it is not
  /// used: the sizes set the spheres' (the scene's material carries their mean diameter).
  GrainMaterial material;
  SizeDistribution sizes;  // the paper's: identical, d = 0.2 mm
  EquilibriumTolerances tolerances;
  std::uint64_t max_steps = 20'000'000;  // over the whole preparation
  /// FIRE's largest time step as a fraction of the stiffest contact's sqrt(m*/K_N), taken
  /// afresh for every relaxation (0.35 is a quarter to a half of the stability limit).
  double fire_max_step_fraction = 0.35;
  /// Stage 2's budget: affine steps of the servo to p0 (with friction), and as many stretches
  /// of up to stress_controlled_stretch steps of each stress-controlled relaxation
  /// (frictionless, each stage above p0 and under p0; with friction after a servo that fell
  /// short).
  /// PreparationResult::outer_iterations counts the servo's steps and the stretches under p0.
  int max_servo_iterations = 200;
  /// Steps in one stretch of a stress-controlled relaxation (FIRE's time steps, or the
  /// frictionless enthalpy minimiser's force evaluations): each ends with a progress report
  /// and a possible checkpoint, and restarts FIRE or empties the minimiser's memory.
  std::uint64_t stress_controlled_stretch = 20000;
  /// A packing to start from instead of the gas: brought from its pressure to p0 as a
  /// laboratory compresses a sample further (its particles, cell and springs kept, its friction
  /// replaced by mu_prep, its velocities zeroed): frictionless by the enthalpy minimised under p0,
  /// with friction by the servo. particles must equal its count; initial_solid_fraction and seed
  /// are then not used. Not with checkpoints.
  std::optional<Scene> start;
  std::string start_source;  // where `start` came from (a file name), for the provenance
  std::string scene_source;  // the scene file the options were read from (--scene), for the provenance
};

/// A frictionless preparation's enthalpy minimiser (enthalpy_minimiser.hpp) moves no particle
/// further in one step than this many mean Hertz overlaps of a Z = 6, phi = 0.64 packing at the
/// stage's pressure (SPEC 3). 10 took the fewest steps of 0.3, 1, 3, 10 and 30 (2,000 spheres at
/// 100 kPa; 3 and 10 on 10,000: bench/README.md, "Preparation cost").
inline constexpr double minimiser_step_in_overlaps = 10;

/// minimiser_step_in_overlaps mean Hertz overlaps of a Z = 6, phi = 0.64 packing of spheres of
/// this material (its diameter) under `pressure` (SPEC 3), m: the minimiser's step limit.
double minimiser_step_limit(const theory::Material& material, double pressure);

/// The sizes a preparation makes: options.sizes, or the start's radii as listed ones.
SizeDistribution sizes_in_use(const PreparationOptions& options);
/// Whether its relaxations give every sphere the mean sphere's mass (EngineOptions::
/// equal_masses): where the sizes are unequal, so that FIRE's step is not the smallest spheres'
/// alone. Identical spheres have one mass anyway.
bool relaxes_with_equal_masses(const PreparationOptions& options);
/// The preparation's grains as the theory's material: their elastic constants with the
/// number-mean diameter of sizes_in_use.
theory::Material mean_sphere(const PreparationOptions& options);

/// The largest p0 prepare_packing accepts: where Hertz contacts carrying the mean force of a
/// Z = 6, phi = 0.64 packing (SPEC 3) overlap by this share of the blow-up limit
/// (EngineOptions' overlap_limit_fraction of R_i + R_j). A packing's largest contact forces are
/// several times its mean: a frictionless 10,000-sphere packing blew up on its way to p0 at
/// a share of 0.4 (its largest overlap 3.1 times the mean). Glass, d = 0.2 mm: 4.128e7 Pa.
/// (Hertz contacts are a poor model of glass long before; that is a physical choice, this a
/// numerical limit.) Unequal spheres: the overlap limit of a pair of the smallest, the mean
/// force of the number-mean diameter.
inline constexpr double largest_mean_overlap_share = 0.25;
double largest_preparation_pressure(const PreparationOptions& options);
/// The p0 accepted, as the errors and the command line's help show it: "(0, 4.128e+07]".
std::string preparation_pressure_range(const PreparationOptions& options);

/// An option outside its range. `option` is its name as the Python module's pack() keyword
/// ("n", "p0", "mu_prep", "phi0", "threads", "pressure_tolerance", ...), which the command
/// line spells with '-' for '_' after "--"; `requirement` is what the value must be ("must be
/// in (0, 0.45)"), `value` the value given. what() is "OPTION: REQUIREMENT, got VALUE".
class PreparationOptionError : public InvalidArgument {
 public:
  PreparationOptionError(std::string option, std::string requirement, std::string value);
  std::string option;
  std::string requirement;
  std::string value;
};

/// Throws PreparationOptionError for the first option out of its range (every range the
/// command line and the Python module document); the packing to start from is checked as a
/// scene (validate_scene) and against the count.
void validate_preparation_options(const PreparationOptions& options);

}  // namespace granmod::dem
