#pragma once
// Pair-fluctuation moduli: the paper's fitted polynomials in Z (paper eqs. 5 and 6; SPEC 4),
// fitted for 4 <= Z <= 22/3. Each modulus is phi K / (5 pi d) times a bracket in Z.
#include <string>
#include <vector>

#include "granmod/theory/effective_medium.hpp"

namespace granmod::theory {

/// Which bulk bracket to use. `corrected` (SPEC 4, the default): 2.8 Z + 14.5/Z^3 - 38/Z^2 +
/// 33.6/Z - 12.7. `printed`: the paper's eq. 5 as printed, -2.8 Z - 14.5/Z^3 + 38/Z^2 - 33.6/Z
/// - 12.7, which is negative on the whole range (a negative bulk modulus) and contradicts the
/// paper's own Z = 22/3 limit; kept only for readers checking the paper.
enum class BulkBracket { corrected, printed };

/// Outside [4, 22/3] the polynomials are extrapolations: refused unless allowed explicitly.
enum class Extrapolation { refuse, allow };

inline constexpr double fluctuation_z_min = 4.0;         // frictional isostatic limit
inline constexpr double fluctuation_z_max = 22.0 / 3.0;  // where the theory meets average strain

template <class Real>
Real bulk_bracket(Real z, BulkBracket form) {
  const Real x = Real(1) / z;
  // Horner in 1/Z: c1 x + c2 x^2 + c3 x^3.
  if (form == BulkBracket::printed) {
    return Real(-2.8L) * z - Real(12.7L) + x * (Real(-33.6L) + x * (Real(38) + x * Real(-14.5L)));
  }
  return Real(2.8L) * z - Real(12.7L) + x * (Real(33.6L) + x * (Real(-38) + x * Real(14.5L)));
}

/// Multiplies phi (K_N - K_T) / (5 pi d) in G (eq. 6, first bracket).
template <class Real>
Real shear_normal_bracket(Real z) {
  const Real x = Real(1) / z;
  return Real(1.7L) * z - Real(7.6L) + x * (Real(20.2L) + x * (Real(-22.8L) + x * Real(8.7L)));
}

/// Multiplies phi K_T / (5 pi d) in G (eq. 6, second bracket).
template <class Real>
Real shear_tangential_bracket(Real z) {
  const Real x = Real(1) / z;
  return Real(6.6L) * z - Real(46) + x * (Real(128.6L) + x * (Real(-154.7L) + x * Real(66.9L)));
}

/// Moduli without range checks (for tests and plots of the raw polynomials).
template <class Real>
Moduli<Real> pair_fluctuation_moduli_unchecked(Real coordination, Real solid_fraction, Real diameter,
                                               Real normal_stiffness, Real tangential_stiffness, BulkBracket form) {
  const Real pi = Real(3.14159265358979323846264338327950288L);
  const Real scale = solid_fraction / (Real(5) * pi * diameter);
  return {scale * normal_stiffness * bulk_bracket(coordination, form),
          scale * ((normal_stiffness - tangential_stiffness) * shear_normal_bracket(coordination) +
                   tangential_stiffness * shear_tangential_bracket(coordination))};
}

struct FluctuationModuli {
  Moduli<double> moduli;
  std::vector<std::string> warnings;  // extrapolation, printed bracket, non-positive moduli
};

/// Range-checked pair-fluctuation moduli. Z outside [4, 22/3] throws granmod::InvalidArgument
/// unless `extrapolation` is allow, in which case the result carries a warning.
FluctuationModuli pair_fluctuation_moduli(double coordination, double solid_fraction, double diameter,
                                          double normal_stiffness, double tangential_stiffness, BulkBracket form,
                                          Extrapolation extrapolation);

}  // namespace granmod::theory
