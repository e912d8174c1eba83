#pragma once
// FIRE (Bitzek, Koskinen, Gaehler, Moseler & Gumbsch, PRL 97, 170201, 2006): velocity-Verlet
// dynamics whose velocities are turned towards the forces while the power is positive, and
// stopped when it turns negative. Rotations take part with their own mixing when the contact
// law has tangential springs.
#include <cmath>
#include <cstdint>
#include <functional>

#include "granmod/dem/engine.hpp"
#include "granmod/dem/state_measures.hpp"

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

/// Stress control: the cell takes part in the relaxation as more degrees of freedom, its
/// symmetric strain driven by the generalised force V (sigma - p0 I) (sigma the contact stress,
/// compression positive), so FIRE minimises the enthalpy U + p0 V over the particles and the
/// cell's size and shape together (the variable-cell relaxation of atomistic codes; for
/// frictionless spheres, Dagois-Bohy et al., PRL 109, 095703, 2012). The relaxed state then
/// carries p0 with no deviatoric stress and balanced forces at once, where an outer loop of
/// fixed-cell relaxations and affine steps meets rearrangements near jamming (SPEC 8).
struct CellControl {
  double pressure;  // p0, Pa
  /// Inertia of the cell coordinates L * strain (L = V^(1/3)), kg. With a fixed share of
  /// the particles' mass the cell's frequency, sqrt(L theta / M), falls as N^(-1/3) like the
  /// packing's slowest modes.
  double mass;
};

struct FireResult {
  std::uint64_t steps;
  bool converged;
};

namespace fire_detail {

// FIRE's power P = F.v and the squared norms of the velocities and the accelerations, in
// acceleration space (the cell's in its length coordinates L * strain), summed cell first.
struct Power {
  double power = 0.0, v_norm = 0.0, a_norm = 0.0, w_norm = 0.0, b_norm = 0.0;

  void add_cell(const Mat3& cell_force, const Mat3& strain_rate, const Mat3& cell_push, double length_squared) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        power += cell_force.m[a][b] * strain_rate.m[a][b];
        v_norm += length_squared * strain_rate.m[a][b] * strain_rate.m[a][b];
        a_norm += length_squared * cell_push.m[a][b] * cell_push.m[a][b];
      }
  }

  template <bool with_rotations, class Forces, class Velocities, class Inverse>
  void add_particles(const Forces& f, const Forces& t, const Velocities& v, const Velocities& w,
                     const Inverse& inverse_mass, const Inverse& inverse_inertia) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      power += dot(f[i], v[i]);
      v_norm += norm_squared(v[i]);
      a_norm += norm_squared(f[i]) * inverse_mass[i] * inverse_mass[i];
      if constexpr (with_rotations) {
        power += dot(t[i], w[i]);
        w_norm += norm_squared(w[i]);
        b_norm += norm_squared(t[i]) * inverse_inertia[i] * inverse_inertia[i];
      }
    }
  }
};

}  // namespace fire_detail

/// Runs FIRE until `converged(engine)` (checked every `check_every` steps) or max_steps.
/// With `cell`, the cell relaxes too (CellControl); the forces are then evaluated once more
/// at the end, so that the state returned is consistent with its last strain.
template <class Model>
FireResult fire_relax(Engine<Model>& engine, const FireOptions& options,
                      const std::function<bool(const Engine<Model>&)>& converged, const CellControl* cell = nullptr) {
  double dt = options.initial_time_step;
  double alpha = options.alpha_start;
  int positive_steps = 0;
  auto& v = engine.velocities();
  auto& w = engine.angular_velocities();
  const auto& inverse_mass = engine.inverse_mass();
  const auto& inverse_inertia = engine.inverse_inertia();
  Mat3 strain_rate;  // of the cell, symmetric, 1/s
  Mat3 cell_force;   // on the strain, V (sigma - p0 I), J
  Mat3 cell_push;    // cell_force over the inertia in strain units, L^2 M: 1/s^2
  auto push_cell = [&] {
    const double volume = engine.scene().cell.volume();
    // The symmetric part: a strain rate without spin (with friction, sigma of an unbalanced
    // state need not be symmetric).
    const Mat3 stress = contact_stress(engine);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        cell_force.m[a][b] = volume * (0.5 * (stress.m[a][b] + stress.m[b][a]) - (a == b ? cell->pressure : 0.0));
    cell_push = (1.0 / (std::cbrt(volume * volume) * cell->mass)) * cell_force;
  };
  if (cell) push_cell();
  auto finish = [&](FireResult result) {
    if (cell) engine.compute_forces(0.0);
    return result;
  };
  for (std::uint64_t step = 0; step < options.max_steps; ++step) {
    if (step % static_cast<std::uint64_t>(options.check_every) == 0 && converged(engine)) {
      return finish({step, true});
    }
    // Power and norms in acceleration space, so grains of any mass mix alike (the cell's in
    // its length coordinates L * strain).
    const auto f = engine.forces(), t = engine.torques();  // views that a step may move
    fire_detail::Power sums;
    if (cell) {
      const double length_squared = std::cbrt(engine.scene().cell.volume() * engine.scene().cell.volume());
      sums.add_cell(cell_force, strain_rate, cell_push, length_squared);
    }
    sums.add_particles<Model::tangential>(f, t, v, w, inverse_mass, inverse_inertia);
    const double v_norm = sums.v_norm, a_norm = sums.a_norm, w_norm = sums.w_norm, b_norm = sums.b_norm;
    if (sums.power > 0.0) {
      const double scale_v = a_norm > 0.0 ? alpha * std::sqrt(v_norm / a_norm) : 0.0;
      const double scale_w = b_norm > 0.0 ? alpha * std::sqrt(w_norm / b_norm) : 0.0;
      for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = (1 - alpha) * v[i] + (scale_v * inverse_mass[i]) * f[i];
        if constexpr (Model::tangential) w[i] = (1 - alpha) * w[i] + (scale_w * inverse_inertia[i]) * t[i];
      }
      strain_rate = (1 - alpha) * strain_rate + scale_v * cell_push;
      if (++positive_steps > options.delay_steps) {
        dt = std::min(dt * options.increase, options.max_time_step);
        alpha *= options.alpha_shrink;
      }
    } else {
      engine.zero_velocities();
      strain_rate = Mat3{};
      dt *= options.decrease;
      alpha = options.alpha_start;
      positive_steps = 0;
    }
    engine.step(dt);
    if (cell) {
      // Symplectic Euler for the cell, after the particles' step.
      push_cell();
      strain_rate = strain_rate + dt * cell_push;
      engine.strain_affinely(dt * strain_rate);
    }
  }
  return finish({options.max_steps, converged(engine)});
}

}  // namespace granmod::dem
