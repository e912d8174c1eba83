#pragma once
// The contact laws of one contact (SPEC 1) as a plain function of the two spheres' state:
// Hertz normal force with optional viscous damping; the incremental Mindlin spring with
// history, turned with the contact frame and capped by Coulomb friction; the torques. Written
// once for any Real: double, or dem::Lanes for several contacts at once (the engine's force
// loop). The Hertz-Mindlin relations are theory/'s functions, not a second copy.
#include "granmod/dem/contact_model.hpp"
#include "granmod/dem/lanes.hpp"
#include "granmod/dem/scene.hpp"
#include "granmod/dem/vec3.hpp"
#include "granmod/theory/hertz_mindlin.hpp"

namespace granmod::dem {

template <class Real>
Vector3<Real> select(decltype(Real{} < Real{}) mask, const Vector3<Real>& when_true, const Vector3<Real>& when_false) {
  return {select(mask, when_true.x, when_false.x), select(mask, when_true.y, when_false.y),
          select(mask, when_true.z, when_false.z)};
}

/// Lane k of a vector of Lanes.
inline Vec3 lane(const Vector3<Lanes>& v, int k) { return {v.x[k], v.y[k], v.z[k]}; }

/// Incremental Mindlin (SPEC 1): the spring (force on `second`) after the contact points moved
/// apart by `displacement` in the tangent plane, dT = -K_T du_t. `stiffness` is K_T, or K_T dt
/// when `displacement` is a velocity. The force loop and the affine strain both load it here.
template <class Real>
Vector3<Real> mindlin_loaded(const Vector3<Real>& spring, Real stiffness, const Vector3<Real>& displacement) {
  return spring - stiffness * displacement;
}

/// Coulomb (SPEC 1): the spring scaled back to |T| = cap = mu_f P where it exceeds it (sliding).
template <class Real>
Vector3<Real> coulomb_capped(const Vector3<Real>& spring, Real cap) {
  using std::sqrt;
  const Real magnitude_squared = norm_squared(spring);
  const auto slides = magnitude_squared > cap * cap;
  if (!any(slides)) return spring;
  return select(slides, (cap / sqrt(magnitude_squared)) * spring, spring);
}

/// What the laws need of a contact's two spheres ("first" and "second").
template <class Real>
struct ContactState {
  Vector3<Real> branch;                           // x_second - x_first (nearest image), m; shorter than the radii sum
  Real radius_first, radius_second;               // m
  Vector3<Real> velocity_first, velocity_second;  // m/s
  Vector3<Real> angular_velocity_first, angular_velocity_second;  // rad/s (tangential laws)
  Vector3<Real> spring;  // stored tangential force on `second`, N (tangential laws)
  Real effective_mass;   // m_i m_j / (m_i + m_j), kg (damped scenes only)
};

template <class Real>
struct ContactForce {
  Vector3<Real> force;                              // total force on `second` by `first`, N
  Vector3<Real> spring;                             // the tangential history after this step, N
  Vector3<Real> torque_on_first, torque_on_second;  // N m
  Real normal_force;                                // elastic Hertz part, N
  Real overlap;                                     // m
};

/// The laws of `Model` for one contact over a step of `dt` (the time over which the velocities
/// moved the spheres; it sets the spring increment). `material` carries E* and G*; the radii
/// come from `state`.
template <class Model, class Real>
ContactForce<Real> contact_force(const theory::HertzMindlinPair<double>& material, const ContactParameters& contact,
                                 const ContactState<Real>& state, double dt) {
  using std::sqrt;
  ContactForce<Real> out;
  const Real distance_squared = norm_squared(state.branch);
  // 1/|r| as |r| / |r|^2: the square root and the division run side by side instead of one
  // after the other.
  const Real distance = sqrt(distance_squared);
  const Real overlap = state.radius_first + state.radius_second - distance;
  const Vector3<Real> n = (distance * (Real(1.0) / distance_squared)) * state.branch;
  const theory::HertzMindlinPair<Real> pair = theory::with_radii(
      theory::HertzMindlinPair<Real>{material.effective_modulus, material.effective_shear_modulus, 0.0},
      state.radius_first, state.radius_second);
  const auto response = theory::contact_response(pair, overlap);
  Real normal = response.normal_force;
  if (contact.normal_damping_ratio > 0.0) {
    normal -= 2 * contact.normal_damping_ratio * sqrt(state.effective_mass * response.normal_stiffness) *
              dot(state.velocity_second - state.velocity_first, n);
  }
  out.force = normal * n;
  out.normal_force = response.normal_force;
  out.overlap = overlap;
  if constexpr (Model::tangential) {
    // Contact point at distance R - delta/2 from each centre, so a rigid rotation of the pair
    // makes no slip.
    const Real lever_first = state.radius_first - 0.5 * overlap;
    const Real lever_second = state.radius_second - 0.5 * overlap;
    const Vector3<Real> relative =
        state.velocity_second - state.velocity_first -
        cross(lever_first * state.angular_velocity_first + lever_second * state.angular_velocity_second, n);
    const Vector3<Real> slip_velocity = relative - dot(relative, n) * n;
    // Turn the stored spring into the new tangent plane, keeping its magnitude: project, then
    // scale by sqrt(|T|^2 / |T_t|^2) = (1 - u)^-1/2, u = (T.n)^2 / |T|^2 the squared angle the
    // normal turned through. u is tiny in a resolved step, and there the series to u^3 is exact
    // to rounding (next term 35/128 u^4) and keeps a division and a root off the chain.
    Vector3<Real> spring = state.spring;
    const Real before = norm_squared(spring);
    const auto has_spring = before > Real(0.0);
    const Real along = dot(spring, n);
    const Vector3<Real> projected = spring - along * n;
    const Real u = along * along * (Real(1.0) / before);  // NaN without a spring: not selected
    const auto small = u < Real(1e-4);
    Real scale = 1.0 + u * (0.5 + u * (0.375 + u * 0.3125));
    if (any(has_spring && !small)) {
      const Real after = norm_squared(projected);
      scale = select(small, scale, select(after > Real(0.0), sqrt(before / after), Real(1.0)));
    }
    spring = select(has_spring, scale * projected, spring);
    spring = mindlin_loaded(spring, response.tangential_stiffness * dt, slip_velocity);
    if constexpr (Model::sliding) spring = coulomb_capped(spring, contact.friction * response.normal_force);
    out.spring = spring;
    Vector3<Real> tangential = spring;
    if (contact.tangential_damping_ratio > 0.0) {
      tangential -=
          (2 * contact.tangential_damping_ratio * sqrt(state.effective_mass * response.tangential_stiffness)) *
          slip_velocity;
    }
    out.force += tangential;
    // Both spheres feel (R - delta/2) c with c = -n x T.
    const Vector3<Real> lever = -cross(n, tangential);
    out.torque_on_first = lever_first * lever;
    out.torque_on_second = lever_second * lever;
  }
  return out;
}

}  // namespace granmod::dem
