#include "granmod/workflows/prediction_columns.hpp"

#include <cmath>

#include "granmod/base/errors.hpp"

namespace granmod::workflows {

std::array<double, prediction_columns.size()> prediction_values(double z, double phi, double pressure,
                                                                const theory::Prediction& p) {
  return {z,
          phi,
          pressure,
          p.mean_normal_force,
          p.normal_stiffness,
          p.tangential_stiffness,
          p.average_strain.bulk,
          p.average_strain.shear,
          p.fluctuation.bulk,
          p.fluctuation.shear,
          p.normalised.average_strain.bulk,
          p.normalised.average_strain.shear,
          p.normalised.fluctuation.bulk,
          p.normalised.fluctuation.shear,
          p.normalised.fluctuation_over_average_strain.bulk,
          p.normalised.fluctuation_over_average_strain.shear,
          p.size_factor};
}

RefitRow refit_row(const theory::RefitTheory& refit, double z, double pressure, theory::Prediction& p,
                   bool extrapolate) {
  RefitRow row;
  for (const auto& reason :
       theory::refit_range_warnings(refit, z, pressure, p.tangential_stiffness / p.normal_stiffness)) {
    if (!extrapolate) {
      row.refused = reason;
      row.extrapolation_would_help = true;
      return row;
    }
    p.warnings.push_back("refit: " + reason);
  }
  const auto normalised = theory::refit_normalised(refit, z);
  row.values = {normalised.bulk * p.modulus_scale, normalised.shear * p.modulus_scale, normalised.bulk,
                normalised.shear};
  // A modulus is finite and positive: where the refit's polynomial leaves that, it is no answer.
  for (double value : row.values) {
    if (!(std::isfinite(value) && value > 0)) {
      row.refused = "the refit gives a modulus of " + format_number(value) + " at Z* = " + format_number(z) +
                    ", not a finite positive number";
      return row;
    }
  }
  return row;
}

}  // namespace granmod::workflows
