#pragma once
// Making the paper's initial states (SPEC 5, 8): a random gas compressed isotropically, under
// stress control, to p0 with the preparation friction mu_prep, to static equilibrium.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/measure.hpp"
#include "granmod/dem/preparation_options.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::dem {

/// A blow-up during preparation, with the last relaxed state before it.
class PreparationBlowUp : public BlowUp {
 public:
  PreparationBlowUp(const std::string& what, Scene last_good) : BlowUp(what), last_good_state(std::move(last_good)) {}
  Scene last_good_state;
};

/// The preparation's stages (SPEC 8): compress the gas (frictionless: minimise under 8.26 MPa),
/// come down to p0 from above, relax with the cell under p0 (stress), the servo's affine steps
/// (with friction). Checkpoints store the stage by its number: the order is fixed.
enum class PreparationStage : std::uint8_t { compress, above_p0, stress, servo };
/// "compress", "above_p0", "stress" or "servo".
const char* to_string(PreparationStage stage);

struct PreparationProgress {
  PreparationStage stage;  // compress (coming down from above p0 too), servo or stress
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
  ContactLaw contact_law;             // the compile-time law used (to_string: "hertz", ...)
  std::uint64_t resumed_at_step = 0;  // the checkpoint's step when resumed from one, else 0
};

/// A random non-overlapping gas of spheres with these radii (m) in a cube (random sequential
/// addition in their order, seeded). Throws granmod::InvalidArgument above solid fraction 0.45
/// (addition jams there).
Scene random_gas(const std::vector<double>& radii, double solid_fraction, std::uint64_t seed);
/// The same of identical spheres.
Scene random_gas(std::size_t particles, double radius, double solid_fraction, std::uint64_t seed);

/// Throws granmod::InvalidArgument for bad options (validate_preparation_options, and a start
/// with checkpoints); throws BlowUp if the physics breaks down.
PreparationResult prepare_packing(const PreparationOptions& options,
                                  const std::function<void(const PreparationProgress&)>& progress = {},
                                  const PreparationCheckpoints& checkpoints = {});

}  // namespace granmod::dem
