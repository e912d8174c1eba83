#pragma once
// Relaxation at fixed cell to static equilibrium (SPEC 5, 8), shared by the preparation and the
// strain probes: FIRE until the force-carrying backbone balances to a tolerance.
#include <cmath>
#include <cstdint>

#include "granmod/dem/fire.hpp"
#include "granmod/dem/measure.hpp"

namespace granmod::dem {

/// The backbone balances to `tolerance` (largest net force, and torque / R, over the mean
/// contact force); rattlers, which carry no stress and creep out of their last contacts
/// slowly (SPEC 8), to a hundred times it. A state that is mostly rattlers is not a packing.
bool backbone_balanced(const Measurement& m, double tolerance);

struct RelaxOptions {
  double tolerance = 1e-4;
  std::uint64_t max_steps = 200000;
  /// FIRE's largest step as a fraction of the stiffest contact's sqrt(m*/K_N), taken afresh at
  /// each call: it shrinks as p^(-1/6) when over-compressed, where a fixed large step would
  /// stall FIRE (SPEC 8).
  double max_step_fraction = 0.35;
  double time_scale_cap = INFINITY;  // s; the time scale to use when there are no contacts yet
  double unjammed_pressure = 0.0;    // Pa; below it a state counts as relaxed (it only fades)
};

/// Relaxes, then zeroes the velocities. Returns the steps taken and whether it balanced.
template <class Model>
FireResult relax_to_balance(Engine<Model>& engine, const RelaxOptions& options) {
  const double contact_time = std::min(engine.critical_time_step(), options.time_scale_cap);
  FireOptions fire{0.05 * contact_time, options.max_step_fraction * contact_time};
  fire.max_steps = options.max_steps;
  const double tolerance = options.tolerance;
  const auto result = fire_relax<Model>(engine, fire, [&](const Engine<Model>& e) {
    if (e.contact_count() == 0) return true;
    if (options.unjammed_pressure > 0 && e.contact_stress().trace() / 3 < options.unjammed_pressure) return true;
    // Cheap test over every particle first; the backbone test (rattlers removed) only when
    // the worst particle is within reach of the tolerance.
    const double mean_force = e.balance().mean_normal_force;
    double worst = 0.0;
    for (std::size_t i = 0; i < e.forces().size(); ++i) {
      worst = std::max(worst, norm(e.forces()[i]));
      if constexpr (Model::tangential) worst = std::max(worst, norm(e.torques()[i]) / e.particles().radius[i]);
    }
    if (worst <= tolerance * mean_force) return true;
    if (worst > 100 * tolerance * mean_force) return false;
    return backbone_balanced(measure(e), tolerance);
  });
  engine.zero_velocities();
  return result;
}

}  // namespace granmod::dem
