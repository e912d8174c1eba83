#pragma once
// The closed form recalibrated on simulations (issue 25): normalised moduli, over
// phi (1 - x0) <K_N> / (pi d) as the paper plots them (SPEC 3, 4), as functions of Z* with
// coefficients fitted to measured moduli (stats/theory_fit.hpp). Two forms:
// - paper: the pair-fluctuation brackets' form (paper eqs. 5, 6), bulk B(Z) / 5 and shear
//   S(Z) / 5 with B, S = a Z + b/Z^3 + c/Z^2 + d/Z + e. S stands for (1 - r) S_N + r S_T at the
//   data's r = K_T/K_N: data at one r cannot tell the two shear brackets apart.
// - scaling: the average-strain moduli times a straight line in Z - 4 (the distance from the
//   frictional isostatic point, where G / K_N ~ Z - 4 near jamming): bulk Z/3 (k0 + k1 (Z - 4)),
//   shear Z (2 + 3 r) / 10 (g0 + g1 (Z - 4)).
// Both are linear in their coefficients: a modulus is basis(Z) . coefficients.
#include <string>
#include <vector>

#include "granmod/theory/effective_medium.hpp"

namespace granmod::theory {

enum class RefitForm { paper, scaling };
enum class RefitModulus { bulk, shear };

/// "paper" or "scaling"; throws granmod::InvalidArgument for anything else.
RefitForm refit_form_from_name(const std::string& name);
const char* refit_form_name(RefitForm form);

/// Coefficients per modulus: 5 (paper) or 2 (scaling), in the order of refit_basis.
std::size_t refit_coefficient_count(RefitForm form);
/// The row that multiplies the coefficients: paper {Z, Z^-3, Z^-2, Z^-1, 1} / 5; scaling
/// AS(Z) {1, Z - 4} with AS = Z/3 (bulk) or Z (2 + 3 r) / 10 (shear).
std::vector<double> refit_basis(RefitForm form, RefitModulus modulus, double coordination, double stiffness_ratio);
/// The average-strain normalised modulus, Z/3 or Z (2 + 3 r)/10 (SPEC 2): what the theory meets
/// at Z = 22/3, and what a constrained fit is held to there.
double average_strain_normalised(RefitModulus modulus, double coordination, double stiffness_ratio);

/// Where the data behind a fit lie: a prediction outside is an extrapolation.
struct RefitRange {
  double z_min, z_max;                // Z*
  double pressure_min, pressure_max;  // p, Pa
  double friction_min, friction_max;  // mu_prep
};

struct RefitTheory {
  RefitForm form = RefitForm::paper;
  std::vector<double> bulk, shear;  // coefficients, refit_coefficient_count(form) each
  double stiffness_ratio = 0.0;     // K_T/K_N of the data (the shear's S is for this r)
  RefitRange range{};
};

/// The paper's own coefficients in the paper form (SPEC 4, the corrected bulk bracket; the
/// shear's S = (1 - r) S_N + r S_T at r = `stiffness_ratio`): the fit's baseline.
RefitTheory paper_coefficients(double stiffness_ratio, const RefitRange& range);

/// Throws granmod::InvalidArgument naming the field when the coefficients are not
/// refit_coefficient_count(form) finite numbers, r is not in (0, 1], or the range is empty.
void validate_refit(const RefitTheory& theory);

/// Normalised moduli at Z (no range check; see refit_range_warnings).
Moduli<double> refit_normalised(const RefitTheory& theory, double coordination);

/// What makes a prediction at (Z, p, K_T/K_N) an extrapolation of the fit, one line each;
/// empty inside the range.
std::vector<std::string> refit_range_warnings(const RefitTheory& theory, double coordination, double pressure,
                                              double stiffness_ratio);

}  // namespace granmod::theory
