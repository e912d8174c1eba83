#pragma once
// Relaxation at fixed cell to static equilibrium (SPEC 5, 8), shared by the preparation and the
// strain probes: FIRE until the force-carrying backbone balances to a tolerance.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>

#include "granmod/base/errors.hpp"
#include "granmod/dem/equilibrium.hpp"
#include "granmod/dem/fire.hpp"
#include "granmod/dem/measure.hpp"

namespace granmod::dem {

/// The backbone balances to `tolerance` (largest net force, and torque / R, over the mean
/// contact force); rattlers, which carry no stress and creep out of their last contacts
/// slowly (SPEC 8), to a hundred times it. A state that is mostly rattlers is not a packing.
bool backbone_balanced(const Measurement& m, double tolerance);

/// The cell's inertia under stress control, as a share of the particles' mass (CellControl).
/// A tenth: fewest steps to p0 among 0.01, 0.1, 1 and 10 times the mass (200 frictionless
/// spheres, 100 Pa: 0.8-1.0, 0.54-0.87, 1.36-1.43 and 1.16-1.25 million steps, seeds 1 and 2;
/// at 100 kPa 0.1 and 0.01 alike). Cell and packing slow down alike with N.
inline constexpr double cell_inertia_share = 0.1;

/// backbone_balanced for the engine's state, with a cheap test over every particle first: the
/// backbone test (rattlers removed) runs only when the worst particle is within reach of the
/// tolerance.
template <class Model>
bool forces_balanced(const Engine<Model>& engine, double tolerance) {
  const double mean_force = balance(engine).mean_normal_force;
  double worst = 0.0;
  for (std::size_t i = 0; i < engine.forces().size(); ++i) {
    worst = std::max(worst, norm(engine.forces()[i]));
    if constexpr (Model::tangential) {
      worst = std::max(worst, norm(engine.torques()[i]) / engine.particles().radius[i]);
    }
  }
  if (worst <= tolerance * mean_force) return true;
  if (worst > 100 * tolerance * mean_force) return false;
  return backbone_balanced(measure(engine), tolerance);
}

struct RelaxOptions {
  /// Balanced: the backbone to tolerances.unbalanced (forces_balanced); under a target pressure
  /// the stress within tolerances.pressure and tolerances.deviatoric too.
  EquilibriumTolerances tolerances;
  std::uint64_t max_steps = 200000;
  /// FIRE's largest step as a fraction of the stiffest contact's sqrt(m*/K_N), taken afresh at
  /// each call: it shrinks as p^(-1/6) when over-compressed, where a fixed large step would
  /// stall FIRE (SPEC 8).
  double max_step_fraction = 0.35;
  double time_scale_cap = INFINITY;  // s; the time scale to use when there are no contacts yet
  double unjammed_pressure = 0.0;    // Pa; below it a state counts as relaxed (it only fades)
  /// Stress control: the cell relaxes too, under this isotropic stress (CellControl, its
  /// inertia cell_inertia_share of the particles' mass), and the state counts as relaxed only
  /// once its stress is also within the tolerances. unjammed_pressure is then not used.
  /// Empty: the cell stays fixed.
  std::optional<double> target_pressure;  // Pa, > 0
  /// Called at each balance check (every few steps): a caller's way to stop a long relaxation
  /// (Python's Ctrl-C) by throwing; empty: none.
  std::function<void()> check_interrupt;
};

/// Relaxes, then zeroes the velocities. Returns the steps taken and whether it balanced.
template <class Model>
FireResult relax_to_balance(Engine<Model>& engine, const RelaxOptions& options) {
  const double contact_time = std::min(engine.critical_time_step(), options.time_scale_cap);
  FireOptions fire{0.05 * contact_time, options.max_step_fraction * contact_time};
  fire.max_steps = options.max_steps;
  const double tolerance = options.tolerances.unbalanced;
  const bool stress_controlled = options.target_pressure.has_value();
  if (stress_controlled && !(*options.target_pressure > 0)) {
    throw InvalidArgument("relaxation: target pressure must be > 0 Pa, got " + format_number(*options.target_pressure));
  }
  CellControl cell{options.target_pressure.value_or(0.0), 0.0};
  if (stress_controlled) {
    for (std::size_t i = 0; i < engine.inverse_mass().size(); ++i) cell.mass += 1.0 / engine.inverse_mass()[i];
    cell.mass *= cell_inertia_share;
  }
  const auto result = fire_relax<Model>(
      engine, fire,
      [&](const Engine<Model>& e) {
        if (options.check_interrupt) options.check_interrupt();
        if (stress_controlled) {
          return stress_within(contact_stress(e), *options.target_pressure, options.tolerances) &&
                 forces_balanced(e, tolerance);
        }
        if (contact_count(e) == 0) return true;
        if (options.unjammed_pressure > 0 && contact_stress(e).trace() / 3 < options.unjammed_pressure) return true;
        return forces_balanced(e, tolerance);
      },
      stress_controlled ? &cell : nullptr);
  engine.zero_velocities();
  return result;
}

}  // namespace granmod::dem
