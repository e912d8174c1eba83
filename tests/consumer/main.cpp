// Links the installed granmod::theory and granmod::dem and checks closed forms: Gamma(4/3), and
// the volume of a sheared cell (det of its lattice).
#include <cmath>
#include <cstdio>

#include "granmod/dem/cell.hpp"
#include "granmod/theory/prediction.hpp"

int main() {
  const double factor = granmod::theory::stiffness_factor_exponential();
  granmod::theory::PredictionRequest request;
  const auto prediction = granmod::theory::predict(request);
  granmod::dem::Mat3 lattice{};
  lattice.m[0][0] = 2.0, lattice.m[1][1] = 3.0, lattice.m[2][2] = 0.5, lattice.m[0][1] = 7.0;  // b leans along x
  const double volume = granmod::dem::Cell(lattice).volume();
  std::printf("Gamma(4/3) = %.15g, bulk = %.6g Pa, sheared cell volume %.15g\n", factor, prediction.fluctuation.bulk,
              volume);
  return std::abs(factor - 0.8929795115692492) < 1e-15 && prediction.fluctuation.bulk > 0 && volume == 3.0 ? 0 : 1;
}
