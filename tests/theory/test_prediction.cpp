// Whole predictions (SPEC 3, 6): the reference table, the rattler convention, and stability at
// the extremes of pressure, diameter, Poisson ratio and Z against long-double references.
#include <boost/math/special_functions/gamma.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "granmod/base/errors.hpp"
#include "granmod/theory/hertz_mindlin.hpp"
#include "granmod/theory/prediction.hpp"

using namespace granmod::theory;
using Catch::Matchers::WithinRel;

namespace {

Prediction glass(double z, double p0, double phi = 0.64) {
  PredictionRequest request;
  request.packing = PackingState::counting_every_particle(z, phi);
  request.pressure = p0;
  return predict(request);
}

// SPEC 3's closed form of the averaged normal stiffness, in long double:
// K_N = d s [3 pi mu^2 p0 / (2 (1-nu)^2 Z phi)]^(1/3). It takes another route than the library
// (which goes through Pbar and the overlap), so agreement tests both.
long double reference_normal_stiffness(long double z, long double phi, long double p0, long double mu, long double nu,
                                       long double d, long double factor) {
  const long double pi = std::numbers::pi_v<long double>;
  return d * factor * std::cbrt(3 * pi * mu * mu * p0 / (2 * (1 - nu) * (1 - nu) * z * phi));
}

}  // namespace

TEST_CASE("SPEC 6 reference values to 4 significant figures", "[theory][prediction]") {
  struct Row {
    double z, p0, kn, kt, bulk_mpa, shear_mpa;
  };
  const Row rows[] = {{6, 1e6, 2.0943e5, 1.8616e5, 371.7, 444.4},
                      {4, 5e4, 8.8322e4, 7.8508e4, 85.5, 68.7},
                      {6, 1e7, 4.5121e5, 4.0108e5, 800.8, 957.4}};
  for (const Row& row : rows) {
    const Prediction p = glass(row.z, row.p0);
    CHECK_THAT(p.normal_stiffness, WithinRel(row.kn, 5e-5));
    CHECK_THAT(p.tangential_stiffness, WithinRel(row.kt, 5e-5));
    CHECK_THAT(p.fluctuation.bulk / 1e6, WithinRel(row.bulk_mpa, 1e-3));
    CHECK_THAT(p.fluctuation.shear / 1e6, WithinRel(row.shear_mpa, 1e-3));
  }
}

TEST_CASE("p0 = Z phi Pbar / (pi d^2) holds for the mean force", "[theory][prediction]") {
  const Prediction p = glass(5.0, 2e5);
  CHECK_THAT(5.0 * 0.64 * p.mean_normal_force / (std::numbers::pi * 2e-4 * 2e-4), WithinRel(2e5, 1e-15));
}

TEST_CASE("Z* without rattlers uses phi (1 - x0)", "[theory][prediction]") {
  PredictionRequest with_rattlers;
  with_rattlers.packing = PackingState::excluding_rattlers(5.0, 0.64, 0.1);
  PredictionRequest equivalent;
  equivalent.packing = PackingState::counting_every_particle(5.0, 0.64 * 0.9);
  const Prediction a = predict(with_rattlers);
  const Prediction b = predict(equivalent);
  CHECK_THAT(a.mean_normal_force, WithinRel(b.mean_normal_force, 1e-15));
  CHECK_THAT(a.fluctuation.shear, WithinRel(b.fluctuation.shear, 1e-15));
  CHECK(with_rattlers.packing.count() == CoordinationCount::without_rattlers);
  CHECK_THROWS_AS(PackingState::excluding_rattlers(5.0, 0.64, 1.0), granmod::InvalidArgument);
  CHECK_THROWS_AS(PackingState::counting_every_particle(5.0, 1.0), granmod::InvalidArgument);
  CHECK_THROWS_AS(PackingState::counting_every_particle(0.0, 0.6), granmod::InvalidArgument);
}

TEST_CASE("normalised moduli are the brackets over 5", "[theory][prediction]") {
  const Prediction p = glass(5.5, 1e5);
  CHECK_THAT(p.normalised.average_strain.bulk, WithinRel(5.5 / 3, 1e-14));
  CHECK_THAT(p.normalised.fluctuation.bulk, WithinRel(bulk_bracket(5.5, BulkBracket::corrected) / 5, 1e-14));
  CHECK_THAT(p.normalised.fluctuation_over_average_strain.bulk,
             WithinRel(bulk_bracket(5.5, BulkBracket::corrected) / (5 * 5.5 / 3), 1e-14));
}

TEST_CASE("moduli scale as p0^(1/3) from 1 Pa to 1 GPa", "[theory][prediction][extremes]") {
  for (double z : {4.0, 22.0 / 3.0}) {
    const Prediction base = glass(z, 1.0);
    for (double p0 : {1e3, 1e6, 1e9}) {
      const Prediction p = glass(z, p0);
      const double scale = std::cbrt(p0);
      CHECK_THAT(p.fluctuation.bulk, WithinRel(base.fluctuation.bulk * scale, 1e-13));
      CHECK_THAT(p.fluctuation.shear, WithinRel(base.fluctuation.shear * scale, 1e-13));
      CHECK_THAT(p.average_strain.shear, WithinRel(base.average_strain.shear * scale, 1e-13));
    }
  }
}

TEST_CASE("moduli at fixed p0 do not depend on d from 1 um to 1 m", "[theory][prediction][extremes]") {
  PredictionRequest request;
  request.packing = PackingState::counting_every_particle(5.0, 0.6);
  request.material = Material(29e9, 0.2, 1e-3);
  const Prediction base = predict(request);
  for (double d : {1e-6, 1e-4, 1.0}) {
    request.material = Material(29e9, 0.2, d);
    const Prediction p = predict(request);
    CHECK_THAT(p.fluctuation.bulk, WithinRel(base.fluctuation.bulk, 1e-13));
    CHECK_THAT(p.fluctuation.shear, WithinRel(base.fluctuation.shear, 1e-13));
    // K_N itself scales with d at fixed p0.
    CHECK_THAT(p.normal_stiffness, WithinRel(base.normal_stiffness * d / 1e-3, 1e-13));
  }
}

TEST_CASE("double results match long-double references to 1e-12 at the extremes", "[theory][prediction][extremes]") {
  const long double factor = boost::math::tgamma(4.0L / 3.0L);
  for (double p0 : {1.0, 1e5, 1e9}) {
    for (double z : {4.0, 5.5, 22.0 / 3.0}) {
      for (double nu : {1e-9, 0.2, 0.5 - 1e-9, -0.99}) {
        for (double d : {1e-6, 1.0}) {
          PredictionRequest request;
          request.material = Material(29e9, nu, d);
          request.packing = PackingState::counting_every_particle(z, 0.64);
          request.pressure = p0;
          const Prediction p = predict(request);
          const long double kn = reference_normal_stiffness(z, 0.64L, p0, 29e9L, nu, d, factor);
          const long double kt = kn * tangential_to_normal_stiffness_ratio<long double>(nu);
          const auto af = average_strain_moduli<long double>(z, 0.64L, d, kn, kt);
          const auto pf = pair_fluctuation_moduli_unchecked<long double>(z, 0.64L, d, kn, kt, BulkBracket::corrected);
          CHECK_THAT(p.normal_stiffness, WithinRel(static_cast<double>(kn), 1e-12));
          CHECK_THAT(p.tangential_stiffness, WithinRel(static_cast<double>(kt), 1e-12));
          CHECK_THAT(p.average_strain.bulk, WithinRel(static_cast<double>(af.bulk), 1e-12));
          CHECK_THAT(p.average_strain.shear, WithinRel(static_cast<double>(af.shear), 1e-12));
          CHECK_THAT(p.fluctuation.bulk, WithinRel(static_cast<double>(pf.bulk), 1e-12));
          CHECK_THAT(p.fluctuation.shear, WithinRel(static_cast<double>(pf.shear), 1e-12));
          CHECK(std::isfinite(p.fluctuation.shear));
          CHECK(p.fluctuation.shear > 0);
        }
      }
    }
  }
}

TEST_CASE("bad pressures are refused", "[theory][prediction]") {
  CHECK_THROWS_AS(glass(5.0, 0.0), granmod::InvalidArgument);
  CHECK_THROWS_AS(glass(5.0, -1e5), granmod::InvalidArgument);
  CHECK_THROWS_AS(glass(5.0, std::nan("")), granmod::InvalidArgument);
  CHECK_THROWS_AS(glass(3.0, 1e5), granmod::InvalidArgument);
}
