#pragma once
// Average-strain (effective-medium) moduli: every contact moves with the mean strain
// (Digby 1981, Walton 1987; SPEC 2). Moduli in Pa: bulk = (dsigma_kk/3)/deps_kk,
// shear = dsigma_12/dgamma_12 with the engineering shear strain gamma_12 = 2 eps_12.

namespace granmod::theory {

template <class Real>
struct Moduli {
  Real bulk;   // Theta, Pa
  Real shear;  // G, Pa
};

/// Rough contacts, one stiffness for every contact, isotropic fabric (SPEC 2):
/// Theta = Z phi K_N / (3 pi d),  G = Z phi (2 K_N + 3 K_T) / (10 pi d).
/// `solid_fraction` is the one that goes with the count `coordination` (SPEC 3).
template <class Real>
Moduli<Real> average_strain_moduli(Real coordination, Real solid_fraction, Real diameter, Real normal_stiffness,
                                   Real tangential_stiffness) {
  const Real pi = Real(3.14159265358979323846264338327950288L);
  const Real contacts = coordination * solid_fraction / (pi * diameter);
  return {contacts * normal_stiffness / Real(3),
          contacts * (Real(2) * normal_stiffness + Real(3) * tangential_stiffness) / Real(10)};
}

/// Smooth (frictionless) contacts, K_T = 0: Theta = Z phi K_N / (3 pi d), G = Z phi K_N / (5 pi d).
template <class Real>
Moduli<Real> average_strain_moduli_frictionless(Real coordination, Real solid_fraction, Real diameter,
                                                Real normal_stiffness) {
  return average_strain_moduli(coordination, solid_fraction, diameter, normal_stiffness, Real(0));
}

}  // namespace granmod::theory
