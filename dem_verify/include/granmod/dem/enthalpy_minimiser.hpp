#pragma once
// Frictionless packings under a pressure p0 are local minima of the enthalpy H = U + p0 V over
// the particles' positions and the cell's size and shape (U the Hertz energy; Dagois-Bohy et
// al., PRL 109, 095703, 2012). Where FIRE (fire.hpp, CellControl) follows damped dynamics to
// one, and near jamming creeps there over hundreds of thousands of steps limited by the
// stiffest contact's time step (bench/README.md, "Preparation cost"), a quasi-Newton
// minimiser takes steps sized by the curvature it has seen: L-BFGS (Nocedal, Math. Comp. 35,
// 773, 1980) without a line search (one force evaluation a step, as atomistic codes run it),
// each step capped in size so that no contact can jump into a blow-up, and taken back if it
// raises H.
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "granmod/dem/contact_model.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/relax.hpp"
#include "granmod/dem/state_stream.hpp"

namespace granmod::dem {

struct EnthalpyMinimiserOptions {
  double pressure;  // p0, Pa, > 0
  /// Balanced: the backbone's largest net force within tolerances.unbalanced of the mean
  /// contact force (rattlers to 100 times it, backbone_balanced), the pressure within
  /// tolerances.pressure of p0 and q/p within tolerances.deviatoric.
  EquilibriumTolerances tolerances;
  std::uint64_t max_evaluations = 200000;
  /// The largest move of any particle in one step, and of one diameter's span of the cell
  /// (|strain| d), m. A step the curvature calls larger is scaled down to it.
  double max_displacement;
  /// The contact time scale sqrt(m*/K_N) when there are no contacts yet, s: the first step,
  /// before any curvature is seen, is the stiffest contact's compliance (dt^2 / m) times the force.
  double time_scale_cap = INFINITY;
  int memory = 8;  // (step, gradient change) pairs kept
  int check_every = 10;
};

struct EnthalpyMinimiserResult {
  std::uint64_t evaluations;  // force evaluations: the minimiser's steps
  bool converged;
};

/// Where a minimisation stands between two of its steps, beside the engine's state: the
/// L-BFGS pairs (a ring, `newest` the last written), their count, the scale, and the
/// evaluations made so far. With the engine saved at the same moment it resumes the
/// minimisation bit for bit.
struct MinimiserMemory {
  std::vector<std::vector<double>> steps, changes;
  std::vector<double> inverse_curvature;
  std::uint64_t stored = 0, newest = 0;
  double scale = 0.0;
  std::uint64_t evaluation = 0;

  void save(StateWriter& state) const;
  /// Throws InvalidArgument (naming the state's source) when what it holds is not a memory.
  static MinimiserMemory read(StateReader& state);
};

/// A minimisation that may be checkpointed inside: `due(evaluations so far)` is asked before
/// each step, and where it says so `save` is handed the memory; `resume`, when given, continues
/// the minimisation it was saved from (the engine restored from the same checkpoint).
struct MinimiserCheckpoints {
  std::function<bool(std::uint64_t)> due;
  std::function<void(const MinimiserMemory&)> save;
  const MinimiserMemory* resume = nullptr;
};

/// Minimises from the engine's state, then zeroes its velocities. Bit for bit the same with
/// any thread count (the engine's forces are, and its own sums run on one thread).
EnthalpyMinimiserResult minimise_enthalpy(Engine<FrictionlessHertz>& engine, const EnthalpyMinimiserOptions& options,
                                          const MinimiserCheckpoints& checkpoints = {});

/// The minimiser as the frictionless stress-controlled relaxation: under the options' target
/// pressure, to their tolerances, within their steps and with their time scale; no step larger
/// than `max_displacement` (m).
EnthalpyMinimiserResult minimise_enthalpy(Engine<FrictionlessHertz>& engine, const RelaxOptions& options,
                                          double max_displacement, const MinimiserCheckpoints& checkpoints = {});

/// Relaxation to equilibrium by the method that suits the law, the one choice the preparation
/// and `import --p0` share: frictionless under a target pressure the enthalpy minimiser (far
/// fewer steps than FIRE with the cell under the stress; bench/README.md, "Preparation cost"),
/// its steps no larger than `max_displacement` (m) and checkpointed by `checkpoints`; else FIRE
/// (relax_to_balance). The steps counted are the minimiser's force evaluations.
template <class Model>
FireResult relax_to_equilibrium(Engine<Model>& engine, const RelaxOptions& options, double max_displacement,
                                const MinimiserCheckpoints& checkpoints = {}) {
  if constexpr (!Model::tangential) {
    if (options.target_pressure) {
      const EnthalpyMinimiserResult minimised = minimise_enthalpy(engine, options, max_displacement, checkpoints);
      return {minimised.evaluations, minimised.converged};
    }
  }
  return relax_to_balance(engine, options);
}

}  // namespace granmod::dem
