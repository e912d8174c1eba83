// Average-strain moduli (SPEC 2): the identity with the classic closed Hertz-Mindlin formulas,
// the paper's normalisation, and the frictionless limit.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "granmod/theory/effective_medium.hpp"
#include "granmod/theory/prediction.hpp"

using namespace granmod::theory;
using Catch::Matchers::WithinRel;
using std::numbers::pi;

namespace {

// Classic uniform-force Hertz-Mindlin effective medium (Walton 1987), written from SPEC 2.
double classic_bulk(double z, double phi, double mu, double nu, double p0) {
  return std::cbrt(z * z * phi * phi * mu * mu * p0 / (18 * pi * pi * (1 - nu) * (1 - nu)));
}
double classic_shear(double z, double phi, double mu, double nu, double p0) {
  return (5 - 4 * nu) / (5 * (2 - nu)) *
         std::cbrt(3 * z * z * phi * phi * mu * mu * p0 / (2 * pi * pi * (1 - nu) * (1 - nu)));
}

}  // namespace

TEST_CASE("uniform forces reproduce the classic Hertz-Mindlin moduli", "[theory][emt]") {
  for (double nu : {0.0, 0.2, 0.45}) {
    for (double z : {4.0, 6.0, 22.0 / 3.0}) {
      for (double p0 : {1.0, 1e5, 1e9}) {
        PredictionRequest request;
        request.material = Material(29e9, nu, 2e-4);
        request.packing = PackingState::counting_every_particle(z, 0.64);
        request.pressure = p0;
        request.forces = ForceAverage::uniform();
        const Prediction p = predict(request);
        CHECK_THAT(p.average_strain.bulk, WithinRel(classic_bulk(z, 0.64, 29e9, nu, p0), 1e-13));
        CHECK_THAT(p.average_strain.shear, WithinRel(classic_shear(z, 0.64, 29e9, nu, p0), 1e-13));
      }
    }
  }
}

TEST_CASE("average strain in the paper's normalisation is 5Z/3, Z and 5Z/2", "[theory][emt]") {
  const double z = 5.3, phi = 0.62, d = 1e-3, kn = 2.0e5, kt = 1.7e5;
  const auto m = average_strain_moduli(z, phi, d, kn, kt);
  const double unit_n = phi * kn / (5 * pi * d);
  const double unit_t = phi * kt / (5 * pi * d);
  CHECK_THAT(m.bulk, WithinRel(unit_n * 5 * z / 3, 1e-15));
  CHECK_THAT(m.shear, WithinRel((unit_n - unit_t) * z + unit_t * 5 * z / 2, 1e-15));
}

TEST_CASE("frictionless contacts: G = Z phi K_N / (5 pi d) and G/Theta = 3/5", "[theory][emt]") {
  const auto m = average_strain_moduli_frictionless(6.0, 0.64, 2e-4, 1e5);
  CHECK_THAT(m.shear, WithinRel(6.0 * 0.64 * 1e5 / (5 * pi * 2e-4), 1e-15));
  CHECK_THAT(m.shear / m.bulk, WithinRel(0.6, 1e-15));
}
