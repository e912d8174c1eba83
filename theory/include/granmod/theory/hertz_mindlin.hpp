#pragma once
// Hertz-Mindlin contact law (SPEC 1): stateless functions of the overlap, shared by theory/
// and the verification DEM so the two cannot drift apart.
//
// Overlap `delta` is the total approach of the two centres (not half of it). Forces in N,
// stiffnesses in N/m, energies in J. The functions are templates on the scalar so that tests
// can evaluate them in long double as a reference. Preconditions: overlap >= 0, force >= 0.
#include <cmath>

#include "granmod/theory/material.hpp"

namespace granmod::theory {

/// Constants of one contact, in the general two-sphere form (Johnson, Contact Mechanics,
/// ch. 4 and 7), so polydisperse pairs reuse the same functions.
template <class Real>
struct HertzMindlinPair {
  Real effective_modulus;        // E* = [(1-nu1^2)/E1 + (1-nu2^2)/E2]^-1, Pa
  Real effective_shear_modulus;  // G* = [(2-nu1)/mu1 + (2-nu2)/mu2]^-1, Pa
  Real effective_radius;         // R* = R1 R2 / (R1 + R2), m
};

/// Two identical spheres of shear modulus mu, Poisson ratio nu, diameter d:
/// E = 2 mu (1 + nu) gives E* = mu / (1 - nu), G* = mu / (2 (2 - nu)), R* = d / 4.
template <class Real>
HertzMindlinPair<Real> identical_spheres(Real shear_modulus, Real poisson_ratio, Real diameter) {
  return {shear_modulus / (Real(1) - poisson_ratio), shear_modulus / (Real(2) * (Real(2) - poisson_ratio)),
          diameter / Real(4)};
}

inline HertzMindlinPair<double> identical_spheres(const Material& material) {
  return identical_spheres<double>(material.shear_modulus(), material.poisson_ratio(), material.diameter());
}

/// The same materials between spheres of radii r1 and r2: R* = r1 r2 / (r1 + r2).
template <class Real>
HertzMindlinPair<Real> with_radii(HertzMindlinPair<Real> pair, Real r1, Real r2) {
  pair.effective_radius = r1 * r2 / (r1 + r2);
  return pair;
}

/// Radius of the contact disc, a = sqrt(R* delta).
template <class Real>
Real contact_radius(const HertzMindlinPair<Real>& pair, Real overlap) {
  using std::sqrt;
  return sqrt(pair.effective_radius * overlap);
}

/// Hertz normal force P = (4/3) E* R*^(1/2) delta^(3/2) = (4/3) E* a delta; for identical
/// spheres P = (2/3) mu d^(1/2) delta^(3/2) / (1 - nu) (SPEC 1).
template <class Real>
Real normal_force(const HertzMindlinPair<Real>& pair, Real overlap) {
  return Real(4) / Real(3) * pair.effective_modulus * contact_radius(pair, overlap) * overlap;
}

/// Inverse of normal_force: delta = [3 P / (4 E* R*^(1/2))]^(2/3).
template <class Real>
Real overlap_for_normal_force(const HertzMindlinPair<Real>& pair, Real force) {
  using std::cbrt;
  using std::sqrt;
  const Real scaled = Real(3) * force / (Real(4) * pair.effective_modulus * sqrt(pair.effective_radius));
  return cbrt(scaled * scaled);
}

/// Normal stiffness K_N = dP/ddelta = 2 E* a; identical spheres: mu d^(1/2) delta^(1/2) / (1 - nu).
template <class Real>
Real normal_stiffness(const HertzMindlinPair<Real>& pair, Real overlap) {
  return Real(2) * pair.effective_modulus * contact_radius(pair, overlap);
}

/// Mindlin no-slip tangential stiffness K_T = 8 G* a; identical spheres:
/// 2 mu d^(1/2) delta^(1/2) / (2 - nu), so K_T / K_N = 2 (1 - nu) / (2 - nu) (SPEC 1).
template <class Real>
Real tangential_stiffness(const HertzMindlinPair<Real>& pair, Real overlap) {
  return Real(8) * pair.effective_shear_modulus * contact_radius(pair, overlap);
}

/// Everything the DEM force kernel needs from one overlap, with a single square root.
template <class Real>
struct ContactResponse {
  Real normal_force;          // N
  Real normal_stiffness;      // N/m
  Real tangential_stiffness;  // N/m
};

template <class Real>
ContactResponse<Real> contact_response(const HertzMindlinPair<Real>& pair, Real overlap) {
  const Real a = contact_radius(pair, overlap);
  return {Real(4) / Real(3) * pair.effective_modulus * a * overlap, Real(2) * pair.effective_modulus * a,
          Real(8) * pair.effective_shear_modulus * a};
}

/// Elastic energy stored in the normal spring, integral of P ddelta = (2/5) P delta.
template <class Real>
Real normal_elastic_energy(const HertzMindlinPair<Real>& pair, Real overlap) {
  return Real(2) / Real(5) * normal_force(pair, overlap) * overlap;
}

/// Elastic energy stored in the tangential spring carrying `tangential_force_squared` = |T|^2
/// at this overlap: |T|^2 / (2 K_T(delta)) (SPEC 1; the spring's stiffness at the current
/// overlap, as the incremental law loads it).
template <class Real>
Real tangential_elastic_energy(const HertzMindlinPair<Real>& pair, Real overlap, Real tangential_force_squared) {
  return tangential_force_squared / (2 * tangential_stiffness(pair, overlap));
}

/// K_T / K_N for identical spheres, 2 (1 - nu) / (2 - nu): independent of the overlap.
template <class Real>
Real tangential_to_normal_stiffness_ratio(Real poisson_ratio) {
  return Real(2) * (Real(1) - poisson_ratio) / (Real(2) - poisson_ratio);
}

}  // namespace granmod::theory
