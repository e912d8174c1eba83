#pragma once
// The columns of one closed-form prediction, named once: `predict --format csv` and the Python
// module's predict() give the same names in the same order.
#include <array>

#include "granmod/theory/prediction.hpp"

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

}  // namespace granmod::cli
