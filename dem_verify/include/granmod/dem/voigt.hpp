#pragma once
// Voigt notation as the probes and the linear response use it: order 11, 22, 33, 23, 13, 12,
// engineering shear strains (gamma = 2 eps, SPEC 2), compression positive.
#include <array>

#include "granmod/dem/vec3.hpp"

namespace granmod::dem {

/// The strain tensor of a unit Voigt component k: eps_kk = 1 for k < 3, eps_ab = eps_ba = 1/2
/// for the shears (a unit engineering shear).
inline Mat3 voigt_unit_strain(int component) {
  Mat3 eps;
  if (component < 3) {
    eps.m[component][component] = 1.0;
  } else {
    const int pairs[3][2] = {{1, 2}, {0, 2}, {0, 1}};
    const auto& [a, b] = pairs[component - 3];
    eps.m[a][b] = eps.m[b][a] = 0.5;
  }
  return eps;
}

/// The six Voigt components of a (nearly) symmetric tensor, shear parts symmetrised.
inline std::array<double, 6> voigt_components(const Mat3& s) {
  return {s.m[0][0],
          s.m[1][1],
          s.m[2][2],
          0.5 * (s.m[1][2] + s.m[2][1]),
          0.5 * (s.m[0][2] + s.m[2][0]),
          0.5 * (s.m[0][1] + s.m[1][0])};
}

}  // namespace granmod::dem
