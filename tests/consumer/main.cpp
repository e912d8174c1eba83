// Links the installed granmod::theory and checks one closed form: Gamma(4/3).
#include <cmath>
#include <cstdio>

#include "granmod/theory/prediction.hpp"

int main() {
  const double factor = granmod::theory::stiffness_factor_exponential();
  granmod::theory::PredictionRequest request;
  const auto prediction = granmod::theory::predict(request);
  std::printf("Gamma(4/3) = %.15g, bulk = %.6g Pa\n", factor, prediction.fluctuation.bulk);
  return std::abs(factor - 0.8929795115692492) < 1e-15 && prediction.fluctuation.bulk > 0 ? 0 : 1;
}
