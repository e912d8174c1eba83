#include "granmod/theory/refit.hpp"

#include <cmath>

#include "granmod/base/errors.hpp"
#include "granmod/theory/fluctuation.hpp"

namespace granmod::theory {

RefitForm refit_form_from_name(const std::string& name) {
  if (name == "paper") return RefitForm::paper;
  if (name == "scaling") return RefitForm::scaling;
  throw InvalidArgument("refit form must be paper or scaling, got '" + name + "'");
}

const char* refit_form_name(RefitForm form) { return form == RefitForm::paper ? "paper" : "scaling"; }

std::size_t refit_coefficient_count(RefitForm form) { return form == RefitForm::paper ? 5 : 2; }

double average_strain_normalised(RefitModulus modulus, double coordination, double stiffness_ratio) {
  return modulus == RefitModulus::bulk ? coordination / 3 : coordination * (2 + 3 * stiffness_ratio) / 10;
}

std::vector<double> refit_basis(RefitForm form, RefitModulus modulus, double z, double stiffness_ratio) {
  if (form == RefitForm::paper) {
    // Paper eqs. 5, 6: phi K / (5 pi d) times the bracket, so 1/5 over phi K_N / (pi d).
    return {z / 5, 1 / (5 * z * z * z), 1 / (5 * z * z), 1 / (5 * z), 0.2};
  }
  const double as = average_strain_normalised(modulus, z, stiffness_ratio);
  return {as, as * (z - 4)};
}

namespace {

double evaluate(const std::vector<double>& basis, const std::vector<double>& coefficients) {
  double sum = 0.0;
  for (std::size_t k = 0; k < basis.size(); ++k) sum += basis[k] * coefficients[k];
  return sum;
}

void require_coefficients(const char* name, const std::vector<double>& coefficients, std::size_t count) {
  if (coefficients.size() != count) {
    throw InvalidArgument(std::string("refit ") + name + " coefficients: " + std::to_string(count) + " expected, got " +
                          std::to_string(coefficients.size()));
  }
  for (double c : coefficients) {
    if (!std::isfinite(c)) throw InvalidArgument(std::string("refit ") + name + " coefficients must be finite");
  }
}

}  // namespace

RefitTheory paper_coefficients(double stiffness_ratio, const RefitRange& range) {
  RefitTheory theory;
  theory.form = RefitForm::paper;
  theory.stiffness_ratio = stiffness_ratio;
  theory.range = range;
  for (std::size_t k = 0; k < 5; ++k) {
    theory.bulk.push_back(static_cast<double>(corrected_bulk_coefficients[k]));
    theory.shear.push_back((1 - stiffness_ratio) * static_cast<double>(shear_normal_coefficients[k]) +
                           stiffness_ratio * static_cast<double>(shear_tangential_coefficients[k]));
  }
  return theory;
}

// Moduli over p0 of the paper's packings are 10-1000; a million leaves room for any material.
constexpr double largest_normalised_modulus = 1e6;

void validate_refit(const RefitTheory& theory) {
  const std::size_t count = refit_coefficient_count(theory.form);
  require_coefficients("bulk", theory.bulk, count);
  require_coefficients("shear", theory.shear, count);
  if (!(theory.stiffness_ratio > 0 && theory.stiffness_ratio <= 1)) {
    throw InvalidArgument("refit stiffness ratio K_T/K_N must be in (0, 1], got " +
                          format_number(theory.stiffness_ratio));
  }
  const RefitRange& r = theory.range;
  auto require_range = [](const char* name, double low, double high, double floor) {
    if (!(std::isfinite(low) && std::isfinite(high) && low >= floor && low <= high)) {
      throw InvalidArgument(std::string("refit range of ") + name + " must be finite with " + format_number(floor) +
                            " <= min <= max, got [" + format_number(low) + ", " + format_number(high) + "]");
    }
  };
  require_range("Z*", r.z_min, r.z_max, 0.0);
  require_range("p (Pa)", r.pressure_min, r.pressure_max, 0.0);
  require_range("mu_prep", r.friction_min, r.friction_max, 0.0);
  // Over the data's own Z* range both moduli must be positive, and far from overflow: a refit
  // that is not is no fit of any packing (a negated or zeroed coefficient list, 1e308).
  constexpr int samples = 64;
  for (int k = 0; k <= samples; ++k) {
    const double z = r.z_min + (r.z_max - r.z_min) * k / samples;
    const Moduli<double> m = refit_normalised(theory, z);
    for (const auto& [name, value] : {std::pair{"bulk", m.bulk}, std::pair{"shear", m.shear}}) {
      if (!(std::isfinite(value) && value > 0 && value < largest_normalised_modulus)) {
        throw InvalidArgument(std::string("refit ") + name + " modulus over p0 is " + format_number(value) +
                              " at Z* = " + format_number(z) + ", inside its own range: it must be in (0, " +
                              format_number(largest_normalised_modulus) + ")");
      }
    }
  }
}

Moduli<double> refit_normalised(const RefitTheory& theory, double z) {
  return {evaluate(refit_basis(theory.form, RefitModulus::bulk, z, theory.stiffness_ratio), theory.bulk),
          evaluate(refit_basis(theory.form, RefitModulus::shear, z, theory.stiffness_ratio), theory.shear)};
}

std::vector<std::string> refit_range_warnings(const RefitTheory& theory, double z, double pressure,
                                              double stiffness_ratio) {
  std::vector<std::string> warnings;
  const RefitRange& r = theory.range;
  if (z < r.z_min || z > r.z_max) {
    warnings.push_back("Z* = " + format_number(z) + " is outside the refit's data, [" + format_number(r.z_min) + ", " +
                       format_number(r.z_max) + "]");
  }
  if (pressure < r.pressure_min || pressure > r.pressure_max) {
    warnings.push_back("p0 = " + format_number(pressure) + " Pa is outside the refit's data, [" +
                       format_number(r.pressure_min) + ", " + format_number(r.pressure_max) + "] Pa");
  }
  if (std::abs(stiffness_ratio - theory.stiffness_ratio) > 1e-6 * theory.stiffness_ratio) {
    warnings.push_back("K_T/K_N = " + format_number(stiffness_ratio) + " differs from the refit's data, " +
                       format_number(theory.stiffness_ratio) + " (another Poisson ratio): its shear is not this one's");
  }
  return warnings;
}

}  // namespace granmod::theory
