#pragma once
// The columns of one closed-form prediction, named once: `predict --format csv` and the Python
// module's predict() give the same names in the same order, and the same rule for a refit.
#include <array>
#include <optional>
#include <string>

#include "granmod/theory/prediction.hpp"
#include "granmod/theory/refit.hpp"

namespace granmod::workflows {

inline constexpr std::array<const char*, 17> prediction_columns{"Z",
                                                                "phi",
                                                                "p0_Pa",
                                                                "P_mean_N",
                                                                "K_N_N_per_m",
                                                                "K_T_N_per_m",
                                                                "bulk_average_strain_Pa",
                                                                "shear_iso_average_strain_Pa",
                                                                "bulk_fluctuation_Pa",
                                                                "shear_iso_fluctuation_Pa",
                                                                "bulk_average_strain_normalised",
                                                                "shear_iso_average_strain_normalised",
                                                                "bulk_fluctuation_normalised",
                                                                "shear_iso_fluctuation_normalised",
                                                                "bulk_fluctuation_over_average_strain",
                                                                "shear_iso_fluctuation_over_average_strain",
                                                                "size_factor"};

/// One prediction's values in prediction_columns' order.
std::array<double, prediction_columns.size()> prediction_values(double z, double phi, double pressure,
                                                                const theory::Prediction& p);

// The columns a refit of fit-theory adds (predict --brackets, predict(brackets=...)).
inline constexpr std::array<const char*, 4> refit_columns{"bulk_refit_Pa", "shear_iso_refit_Pa",
                                                          "bulk_refit_normalised", "shear_iso_refit_normalised"};

// A refit's moduli of one prediction, in refit_columns' order; or, outside the refit's data
// (Z*, p0, K_T/K_N) and not extrapolating, the first reason, for the caller to refuse with.
// Extrapolating, each reason becomes a warning of the prediction.
struct RefitRow {
  std::optional<std::string> refused;
  bool extrapolation_would_help = false;  // refused for the range alone
  std::array<double, refit_columns.size()> values{};
};

RefitRow refit_row(const theory::RefitTheory& refit, double z, double pressure, theory::Prediction& p,
                   bool extrapolate);

}  // namespace granmod::workflows
