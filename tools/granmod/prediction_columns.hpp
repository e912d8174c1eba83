#pragma once
// The columns of one closed-form prediction, named once: `predict --format csv` and the Python
// module's predict() give the same names in the same order, and the same rule for a refit.
#include <array>
#include <optional>
#include <string>

#include "granmod/theory/prediction.hpp"
#include "granmod/theory/refit.hpp"

namespace granmod::cli {

inline constexpr std::array<const char*, 16> prediction_columns{"Z",
                                                                "phi",
                                                                "p0_Pa",
                                                                "P_mean_N",
                                                                "K_N_N_per_m",
                                                                "K_T_N_per_m",
                                                                "bulk_average_strain_Pa",
                                                                "shear_average_strain_Pa",
                                                                "bulk_fluctuation_Pa",
                                                                "shear_fluctuation_Pa",
                                                                "bulk_average_strain_normalised",
                                                                "shear_average_strain_normalised",
                                                                "bulk_fluctuation_normalised",
                                                                "shear_fluctuation_normalised",
                                                                "bulk_fluctuation_over_average_strain",
                                                                "shear_fluctuation_over_average_strain"};

inline std::array<double, prediction_columns.size()> prediction_values(double z, double phi, double pressure,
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
          p.normalised.fluctuation_over_average_strain.shear};
}

// The columns a refit of fit-theory adds (predict --brackets, predict(brackets=...)).
inline constexpr std::array<const char*, 4> refit_columns{"bulk_refit_Pa", "shear_refit_Pa", "bulk_refit_normalised",
                                                          "shear_refit_normalised"};

// A refit's moduli of one prediction, in refit_columns' order; or, outside the refit's data
// (Z*, p0, K_T/K_N) and not extrapolating, the first reason, for the caller to refuse with.
// Extrapolating, each reason becomes a warning of the prediction.
struct RefitRow {
  std::optional<std::string> refused;
  bool extrapolation_would_help = false;  // refused for the range alone
  std::array<double, refit_columns.size()> values{};
};

inline RefitRow refit_row(const theory::RefitTheory& refit, double z, double pressure, theory::Prediction& p,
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

}  // namespace granmod::cli
