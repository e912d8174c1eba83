#pragma once
// Strain probes (SPEC 5): from an equilibrium state R, a homogeneous strain increment, relaxation
// at fixed cell (F), the opposite increment, relaxation again (B). Friction is taken high enough
// that nothing slides: the probe runs the no-slip Hertz-Mindlin law (no Coulomb check at all).
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "granmod/base/errors.hpp"
#include "granmod/dem/contact_record.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/measurement.hpp"
#include "granmod/dem/scene.hpp"
#include "granmod/stats/irreversibility.hpp"

namespace granmod::dem {

enum class ProbeMode { volume, shear };

/// The probe's contact law (issue 43): no_slip is the paper's (SPEC 5: Hertz-Mindlin springs and
/// rotations, nothing slides); frictionless is the jamming literature's (normal Hertz forces
/// only: no tangential springs, no rotational degrees of freedom, isostatic at Z = 6).
enum class ProbeLaw { no_slip, frictionless };
/// "no-slip" or "frictionless".
const char* to_string(ProbeLaw law);

struct ProbeOptions {
  ProbeMode mode = ProbeMode::volume;
  ProbeLaw law = ProbeLaw::no_slip;
  /// Compression-positive strain: volume e (eps = (e/3) I) or engineering shear g
  /// (eps_12 = eps_21 = g/2). Unset: the size that changes the stress by about 1 % of p,
  /// estimated from the affine moduli of the contact network.
  std::optional<double> strain;
  /// The forward increment itself, as a displacement gradient (x -> (I + gradient) x), in place
  /// of the mode's for `strain` (which must then be given: the modulus is the mode's stress
  /// component over it). What another code applied, e.g. LAMMPS's simple shear
  /// (import-probe --compare); run_tensor_probe ignores it.
  std::optional<Mat3> gradient;
  /// Relaxation: backbone force and torque / mean force. 1e-5 because zeta and chi are
  /// relaxation residue at 1e-4 (3-5 times their value at 1e-6, within a few % at 1e-5) while
  /// the moduli are settled to 0.1 % at either (bench/README.md, "The probe's own convergence").
  double unbalanced_tolerance = 1e-5;
  std::uint64_t max_steps_per_stage = 2'000'000;
  int threads = 1;
  bool central_difference = false;        // also relax -strain from R: removes the Hertz curvature
  double relative_floor = 1e-3;           // for zeta and chi (stats::IrreversibilityOptions)
  bool keep_states = false;               // return R, F and B themselves (ProbeResult::states)
  bool per_contact = false;               // each contact's zeta and chi (irreversibility.contacts)
  std::function<void()> check_interrupt;  // RelaxOptions::check_interrupt of every relaxation
};

struct ProbeStage {
  Mat3 stress;  // contact stress, Pa, compression positive
  std::uint64_t steps;
  double seconds;
  bool converged;
};

/// The probe's three states with their contacts, particles in one order (the engine's), and
/// the increment applied to R: F's cell is (I + forward_gradient) times R's, B's is R's.
struct ProbeStates {
  MeasuredScene reference, forward, backward;
  Mat3 forward_gradient;
};

struct ProbeResult {
  ProbeMode mode;
  double strain;
  double modulus;                         // bulk (dsigma_kk/3)/de or shear dsigma_12/dg, from R -> F (Pa)
  std::optional<double> central_modulus;  // (sigma(+e) - sigma(-e)) / (2 e)
  ProbeStage reference, forward, backward;
  std::optional<ProbeStage> reverse;       // R relaxed at -strain, for the central difference
  stats::Irreversibility irreversibility;  // zeta (contact displacements), chi (contact forces)
  Measurement reference_measurement;
  std::string friction_model;         // what the probe used instead of the file's friction
  std::optional<ProbeStates> states;  // with ProbeOptions::keep_states
};

/// A probe strain the state cannot measure with: zero or |strain| >= 0.1, within the stress's
/// round-off, too small for the relaxation to act on (the message says the smallest to use), or
/// so large that no contact of R survives in both F and B.
class StrainOutOfRange : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// The strain run_probe takes when none is given: the size that changes the stress of `scene`
/// by about 1 % of p (from the affine moduli of its contact network).
double default_probe_strain(const Scene& scene, ProbeMode mode);

/// The smallest |strain| whose affine stress change stands a thousand times clear of the
/// stress's round-off (eps x cell edge / mean overlap, relative): the floor run_probe's strain
/// check applies, for callers that hand the strain to another code (export-lammps --probe).
double smallest_probe_strain(const Scene& scene, ProbeMode mode);

/// Throws StrainOutOfRange for a strain the state cannot measure with, granmod::InvalidArgument
/// for an empty packing, BlowUp if the physics breaks down.
ProbeResult run_probe(const Scene& reference, const ProbeOptions& options);

/// The full stiffness tensor from six nonlinear probes, one per Voigt strain component, each
/// applied to R and relaxed (forward only; with central_difference also -strain from R).
struct TensorProbeResult {
  ElasticTensor elastic;         // secant (or central-difference) columns dsigma / deps_k
  std::array<double, 6> strain;  // per component: eps_kk for 11, 22, 33; gamma for 23, 13, 12
  std::array<ProbeStage, 6> forward;
  std::array<std::optional<ProbeStage>, 6> reverse;
  Measurement reference_measurement;
  std::string friction_model;
  bool converged;
  double seconds;
};

/// `options.mode` is ignored; `options.strain`, when set, is every component's size (unset: the
/// size that changes the stress by about 1 % of p in each). Same errors as run_probe.
TensorProbeResult run_tensor_probe(const Scene& reference, const ProbeOptions& options);

}  // namespace granmod::dem
