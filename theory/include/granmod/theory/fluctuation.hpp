#pragma once
// Pair-fluctuation moduli: the paper's fitted polynomials in Z (paper eqs. 5 and 6; SPEC 4),
// fitted for 4 <= Z <= 22/3. Each modulus is phi K / (5 pi d) times a bracket in Z.
#include <array>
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

/// A bracket's coefficients in the paper's form a Z + b/Z^3 + c/Z^2 + d/Z + e, in that order
/// (the order of refit.hpp's basis).
using BracketCoefficients = std::array<long double, 5>;
inline constexpr BracketCoefficients corrected_bulk_coefficients{2.8L, 14.5L, -38, 33.6L, -12.7L};
inline constexpr BracketCoefficients printed_bulk_coefficients{-2.8L, -14.5L, 38, -33.6L, -12.7L};
inline constexpr BracketCoefficients shear_normal_coefficients{1.7L, 8.7L, -22.8L, 20.2L, -7.6L};
inline constexpr BracketCoefficients shear_tangential_coefficients{6.6L, 66.9L, -154.7L, 128.6L, -46};

template <class Real>
Real bracket(const BracketCoefficients& c, Real z) {
  const Real x = Real(1) / z;
  // Horner in 1/Z: d x + c x^2 + b x^3.
  return Real(c[0]) * z + Real(c[4]) + x * (Real(c[3]) + x * (Real(c[2]) + x * Real(c[1])));
}

template <class Real>
Real bulk_bracket(Real z, BulkBracket form) {
  return bracket(form == BulkBracket::printed ? printed_bulk_coefficients : corrected_bulk_coefficients, z);
}

/// Multiplies phi (K_N - K_T) / (5 pi d) in G (eq. 6, first bracket).
template <class Real>
Real shear_normal_bracket(Real z) {
  return bracket(shear_normal_coefficients, z);
}

/// Multiplies phi K_T / (5 pi d) in G (eq. 6, second bracket).
template <class Real>
Real shear_tangential_bracket(Real z) {
  return bracket(shear_tangential_coefficients, z);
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
