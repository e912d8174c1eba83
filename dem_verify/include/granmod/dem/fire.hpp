#pragma once
// FIRE (Bitzek, Koskinen, Gaehler, Moseler & Gumbsch, PRL 97, 170201, 2006): velocity-Verlet
// dynamics whose velocities are turned towards the forces while the power is positive, and
// stopped when it turns negative. Rotations take part with their own mixing when the contact
// law has tangential springs.
#include <cmath>
#include <cstdint>
#include <functional>

#include "granmod/dem/engine.hpp"

namespace granmod::dem {

struct FireOptions {
  double initial_time_step;  // s
  double max_time_step;      // s; too large a value stalls in stiff over-compressed states (SPEC 8)
  int delay_steps = 5;       // N_min
  double increase = 1.1;     // f_inc
  double decrease = 0.5;     // f_dec
  double alpha_start = 0.1;
  double alpha_shrink = 0.99;  // f_alpha
  std::uint64_t max_steps = 200000;
  int check_every = 10;  // steps between convergence checks
};

struct FireResult {
  std::uint64_t steps;
  bool converged;
};

/// Runs FIRE until `converged(engine)` (checked every `check_every` steps) or max_steps.
template <class Model>
FireResult fire_relax(Engine<Model>& engine, const FireOptions& options,
                      const std::function<bool(const Engine<Model>&)>& converged) {
  double dt = options.initial_time_step;
  double alpha = options.alpha_start;
  int positive_steps = 0;
  auto& v = engine.velocities();
  auto& w = engine.angular_velocities();
  const auto& inverse_mass = engine.inverse_mass();
  const auto& inverse_inertia = engine.inverse_inertia();
  for (std::uint64_t step = 0; step < options.max_steps; ++step) {
    if (step % static_cast<std::uint64_t>(options.check_every) == 0 && converged(engine)) {
      return {step, true};
    }
    // Power and norms in acceleration space, so grains of any mass mix alike.
    const auto f = engine.forces(), t = engine.torques();  // views that a step may move
    double power = 0.0, v_norm = 0.0, a_norm = 0.0, w_norm = 0.0, b_norm = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      power += dot(f[i], v[i]);
      v_norm += norm_squared(v[i]);
      a_norm += norm_squared(f[i]) * inverse_mass[i] * inverse_mass[i];
      if constexpr (Model::tangential) {
        power += dot(t[i], w[i]);
        w_norm += norm_squared(w[i]);
        b_norm += norm_squared(t[i]) * inverse_inertia[i] * inverse_inertia[i];
      }
    }
    if (power > 0.0) {
      const double scale_v = a_norm > 0.0 ? alpha * std::sqrt(v_norm / a_norm) : 0.0;
      const double scale_w = b_norm > 0.0 ? alpha * std::sqrt(w_norm / b_norm) : 0.0;
      for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = (1 - alpha) * v[i] + (scale_v * inverse_mass[i]) * f[i];
        if constexpr (Model::tangential) w[i] = (1 - alpha) * w[i] + (scale_w * inverse_inertia[i]) * t[i];
      }
      if (++positive_steps > options.delay_steps) {
        dt = std::min(dt * options.increase, options.max_time_step);
        alpha *= options.alpha_shrink;
      }
    } else {
      engine.zero_velocities();
      dt *= options.decrease;
      alpha = options.alpha_start;
      positive_steps = 0;
    }
    engine.step(dt);
  }
  return {options.max_steps, converged(engine)};
}

}  // namespace granmod::dem
