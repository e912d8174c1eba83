#pragma once
// When a state counts as static equilibrium (SPEC 5, 8): the three tolerances the preparation,
// FIRE's relaxation and the enthalpy minimiser all stop at, written once.
#include <cmath>

#include "granmod/dem/measurement.hpp"

namespace granmod::dem {

struct EquilibriumTolerances {
  double pressure = 1e-3;    // |p - p0| / p0, under a target pressure
  double deviatoric = 1e-3;  // q / p, under a target pressure
  double unbalanced = 1e-4;  // largest net force (and torque / R) on the backbone / mean contact force
};

/// The stress within the tolerances of an isotropic target p0: |p - p0| <= pressure p0 and
/// q/p <= deviatoric.
inline bool stress_within(const Mat3& stress, double target_pressure, const EquilibriumTolerances& tolerances) {
  return std::abs(stress.trace() / 3 - target_pressure) <= tolerances.pressure * target_pressure &&
         deviatoric_ratio(stress) <= tolerances.deviatoric;
}

}  // namespace granmod::dem
