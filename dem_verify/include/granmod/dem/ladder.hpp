#pragma once
// From one packing to every model of its moduli (issue 5): the closed-form theory of SPEC 2-4
// fed with the packing's own Z*, phi, x0 and p, then the network approximations, the linear
// response and the nonlinear probe, each with its wall time: the speed-accuracy trade.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/measurement.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/stats/force_laws.hpp"
#include "granmod/theory/prediction.hpp"
#include "granmod/theory/refit.hpp"

namespace granmod::dem {

/// The theory's view of a packing. The probes run without sliding, so the network is rough
/// whatever mu_prep made it: rattlers by the frictional rule, Z* and phi (1 - x0) counted
/// without them (SPEC 3), the measured contact pressure as p0.
struct PackingTheory {
  Measurement measurement;  // the no-slip network's measures
  double pressure;          // Pa
  /// The rattlers' share of the solid volume: the theory's phi (1 - x0) is the backbone's solid
  /// fraction, which for unequal spheres is not the rattlers' share by number (at size ratio 3,
  /// 43 % of the spheres but 3 % of the volume: data/scenes). Identical spheres: by number.
  double rattler_volume_fraction;
  theory::Prediction exponential;              // exponential forces, Gamma(4/3)
  theory::Prediction fitted;                   // the best (lowest AIC) of the stats/ families
  theory::Prediction measured;                 // the forces themselves: <f^(1/3)> of the sample
  std::optional<stats::Family> fitted_family;  // none when no family fits (fit_failure says why)
  std::string fit_failure;                     // fitted is NaN then (a crystal's equal forces, say)
  double fitted_stiffness_factor;
  double sample_stiffness_factor;     // <f^(1/3)> of the forces themselves
  double measure_seconds;             // building the network and measuring it
  double fit_seconds;                 // fitting the five families
  double prediction_seconds;          // one closed-form prediction
  std::vector<std::string> warnings;  // Z* outside [4, 22/3] (extrapolated)
};

/// Throws granmod::InvalidArgument when the packing carries no stress or too few forces.
PackingTheory packing_theory(const Scene& scene);

/// The rungs, cheapest first: the closed form with exponential forces, with the fitted law,
/// refitted (with a refit), the three network approximations, the linear response, the
/// nonlinear probe (the reference).
enum class LadderModel {
  theory_exponential,
  theory_fitted,
  theory_refit,
  affine,
  local_particle,
  local_pair,
  linear_response,
  nonlinear
};
/// The rung's name as reports spell it: the enumerator's ("theory_exponential", ...).
const char* to_string(LadderModel model);

struct LadderRung {
  LadderModel model;
  double bulk;        // Pa
  double shear;       // Pa, isotropic (Voigt) average for the tensors; theory's G
  double seconds;     // wall time of this rung alone
  double bulk_error;  // (bulk - nonlinear) / nonlinear
  double shear_error;
  /// Why this rung has no moduli (they are NaN then): the linear-response solver refused (the
  /// conjugate gradients near isostaticity, say). Empty when the rung succeeded.
  std::string failure;
};

struct LadderOptions {
  ProbeOptions probe;                              // the nonlinear rung (six components); mode ignored
  LinearResponseOptions linear;                    // rotations is always on: the probe's contacts are rough
  std::function<void(LadderModel model)> on_rung;  // called before each rung
  /// The closed form refitted by fit-theory (theory/refit.hpp): its rung, theory_refit, takes
  /// the packing's Z* and the exponential forces' scale; outside the refit's data it warns.
  std::optional<theory::RefitTheory> refit;
};

struct Ladder {
  std::vector<LadderRung> rungs;  // in the order above
  PackingTheory theory;
  LinearResponse linear;  // empty when its rung failed
  TensorProbeResult nonlinear;
};

Ladder run_ladder(const Scene& scene, const LadderOptions& options);

}  // namespace granmod::dem
