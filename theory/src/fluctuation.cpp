#include "granmod/theory/fluctuation.hpp"

#include "granmod/base/errors.hpp"

namespace granmod::theory {
namespace {

// Inputs typed as "22/3" or "7.333333" must count as inside the fitted range.
constexpr double range_slack = 1e-9;

}  // namespace

FluctuationModuli pair_fluctuation_moduli(double coordination, double solid_fraction, double diameter,
                                          double normal_stiffness, double tangential_stiffness, BulkBracket form,
                                          Extrapolation extrapolation) {
  require_positive("coordination number Z", coordination);
  require_in_open_interval("solid fraction phi", solid_fraction, 0.0, 1.0, "(0, 1)");
  require_positive("diameter (m)", diameter);
  require_positive("normal stiffness K_N (N/m)", normal_stiffness);
  require_finite("tangential stiffness K_T (N/m)", tangential_stiffness);
  if (tangential_stiffness < 0.0) {
    throw InvalidArgument("tangential stiffness K_T (N/m) must be >= 0, got " + format_number(tangential_stiffness));
  }

  FluctuationModuli result{};
  const bool inside =
      coordination >= fluctuation_z_min - range_slack && coordination <= fluctuation_z_max + range_slack;
  if (!inside) {
    if (extrapolation == Extrapolation::refuse) {
      throw InvalidArgument("coordination number Z = " + format_number(coordination) +
                            " is outside [4, 22/3], the range the pair-fluctuation polynomials "
                            "were fitted on; allow extrapolation explicitly to use them there");
    }
    result.warnings.push_back("Z = " + format_number(coordination) +
                              " is outside [4, 22/3]: the pair-fluctuation moduli are an "
                              "extrapolation of the paper's fitted polynomials");
  }
  if (form == BulkBracket::printed) {
    result.warnings.push_back(
        "bulk bracket as printed in the paper (eq. 5): its sign error makes the bulk modulus "
        "negative; see SPEC 4");
  }
  result.moduli = pair_fluctuation_moduli_unchecked(coordination, solid_fraction, diameter, normal_stiffness,
                                                    tangential_stiffness, form);
  if (!(result.moduli.bulk > 0.0)) {
    result.warnings.push_back("fluctuation bulk modulus is not positive (" + format_number(result.moduli.bulk) +
                              " Pa)");
  }
  if (!(result.moduli.shear > 0.0)) {
    result.warnings.push_back("fluctuation shear modulus is not positive (" + format_number(result.moduli.shear) +
                              " Pa)");
  }
  return result;
}

}  // namespace granmod::theory
