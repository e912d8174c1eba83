// Force-law families: normalisation, mean and CDF against direct numerical integration of the
// density, stiffness factors against theory/'s quadrature, and parameter validation.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <variant>

#include "granmod/base/errors.hpp"
#include "granmod/stats/force_laws.hpp"
#include "granmod/theory/force_average.hpp"
#include "samplers.hpp"

using namespace granmod::stats;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using granmod::test::simpson;

namespace {

std::vector<ForceLaw> example_laws() {
  return {ExponentialLaw(1.3), GammaLaw(2.5, 0.4), WeibullLaw(1.7, 1.1), LognormalLaw(-0.2, 0.6), MuethLaw(0.75, 1.5)};
}

}  // namespace

TEST_CASE("densities integrate to 1, to their mean and to their CDF", "[stats][laws]") {
  for (const ForceLaw& law : example_laws()) {
    INFO(to_string(family_of(law)));
    // [1e-9, 40] holds everything but < 1e-12 of each of these laws.
    auto density = [&law](double f) { return pdf(law, f); };
    CHECK_THAT(simpson(density, 1e-9, 40.0, 400000), WithinAbs(1.0, 1e-6));
    CHECK_THAT(simpson([&](double f) { return f * pdf(law, f); }, 1e-9, 40.0, 400000), WithinRel(mean(law), 1e-6));
    for (double f : {0.3, 1.0, 2.5}) {
      CHECK_THAT(cdf(law, f), WithinAbs(simpson(density, 1e-9, f, 100000), 1e-6));
    }
    CHECK(cdf(law, 0.0) == 0.0);
    CHECK(pdf(law, -1.0) == 0.0);
  }
}

TEST_CASE("the Mueth constant a normalises the density", "[stats][laws]") {
  // Mueth, Jaeger & Nagel fitted a = 3, b = 0.75, beta = 1.5 to a histogram; with b and beta
  // fixed, normalisation alone gives a close to their 3.
  const MuethLaw law(0.75, 1.5);
  CHECK_THAT(law.a, WithinRel(1.0 / simpson([](double f) { return (1 - 0.75 * std::exp(-f * f)) * std::exp(-1.5 * f); },
                                            0.0, 60.0, 600000),
                              1e-9));
  CHECK(law.a > 2.5);
  CHECK(law.a < 3.5);
}

TEST_CASE("stiffness factors: closed forms equal theory's quadrature", "[stats][laws]") {
  for (const ForceLaw& law : example_laws()) {
    INFO(to_string(family_of(law)));
    const double by_quadrature = granmod::theory::stiffness_factor_density([&law](double f) { return pdf(law, f); });
    CHECK_THAT(stiffness_factor(law), WithinRel(by_quadrature, 1e-9));
    CHECK(stiffness_factor(law) <= 1.0);
  }
  CHECK_THAT(stiffness_factor(ExponentialLaw(3.0)), WithinRel(0.8929795115692492, 1e-15));
}

TEST_CASE("log-likelihood equals the sum of log densities", "[stats][laws]") {
  const std::vector<double> forces{0.2, 0.7, 1.1, 1.9, 3.4, 0.05};
  const ForceSample sample(forces);
  for (const ForceLaw& law : example_laws()) {
    INFO(to_string(family_of(law)));
    double direct = 0.0;
    for (double f : sample.sorted()) direct += std::log(pdf(law, f));
    CHECK_THAT(log_likelihood(law, sample), WithinRel(direct, 1e-12));
  }
}

TEST_CASE("family names round-trip and bad parameters are refused", "[stats][laws]") {
  for (Family family : all_families) CHECK(parse_family(to_string(family)) == family);
  CHECK_THROWS_AS(parse_family("pareto"), granmod::InvalidArgument);
  CHECK_THROWS_AS(ExponentialLaw(0.0), granmod::InvalidArgument);
  CHECK_THROWS_AS(GammaLaw(-1.0, 1.0), granmod::InvalidArgument);
  CHECK_THROWS_AS(WeibullLaw(1.0, std::nan("")), granmod::InvalidArgument);
  CHECK_THROWS_AS(LognormalLaw(0.0, 0.0), granmod::InvalidArgument);
  CHECK_THROWS_AS(MuethLaw(1.5, 1.0), granmod::InvalidArgument);
  CHECK(free_parameter_count(MuethLaw(0.5, 1.0)) == 2);
  CHECK(parameters(MuethLaw(0.5, 1.0)).size() == 3);
}

TEST_CASE("a gamma law of nearly equal forces has the normal limit's density and CDF", "[stats][laws]") {
  // A small crystal's forces differ by 1e-7 of their mean and fit shapes k of 1e13: by the
  // central limit theorem Gamma(k, theta) tends to the normal law of mean k theta and standard
  // deviation sqrt(k) theta, to within its skewness 2 / sqrt(k).
  for (double shape : {1e11, 1e13, 1e15}) {
    const double scale = 2.0 / shape;  // mean force 2
    const GammaLaw law(shape, scale);
    for (double z : {-3.0, -0.5, 0.0, 2.0}) {
      INFO("shape " << shape << ", z " << z);
      const double f = (shape + z * std::sqrt(shape)) * scale;
      CHECK_THAT(cdf(law, f), WithinAbs(0.5 * std::erfc(-z / std::sqrt(2.0)), 1e-6));
      const double normal_density = std::exp(-z * z / 2) / std::sqrt(2 * std::numbers::pi) / (std::sqrt(shape) * scale);
      CHECK_THAT(pdf(law, f), WithinRel(normal_density, 1e-4));  // skewness: |z|^3 / (3 sqrt(k))
    }
  }
  // Across the switch to the transform at shape 1e10 the CDF is continuous (Boost's series
  // below, the transform above).
  for (double z : {-3.0, 0.0, 2.0}) {
    const double below = 1e10, above = 1.0000001e10;
    CHECK_THAT(cdf(GammaLaw(above, 1.0), above + z * std::sqrt(above)),
               WithinAbs(cdf(GammaLaw(below, 1.0), below + z * std::sqrt(below)), 1e-9));
  }
  // The fit of such a sample is that law, and its CDF can be read everywhere.
  std::vector<double> forces;
  for (int k = 0; k < 400; ++k) forces.push_back(1.0 + 1e-6 * std::sin(k));
  const ForceSample sample(forces);
  const ForceLaw law = fit(Family::gamma, sample);
  CHECK_THAT(mean(law), WithinRel(1.0, 1e-9));
  CHECK_THAT(cdf(law, 1.0), WithinAbs(0.5, 0.05));
  CHECK(std::get<GammaLaw>(law).shape > 1e11);
  CHECK(cdf(law, 1.0 + 1e-5) > 0.999);
}

TEST_CASE("every family's stiffness factor stays above 0 and at most 1, narrow laws included", "[stats][laws]") {
  for (double k : {0.05, 0.5, 2.0, 30.0, 1e3, 1e6, 1e9, 1e12, 1e15}) {
    INFO("shape " << k);
    const double weibull = stiffness_factor(WeibullLaw(k, 1.0));
    CHECK(weibull > 0.0);
    CHECK(weibull <= 1.0);
    // Gamma(1 + 1/(3k)) / Gamma(1 + 1/k)^(1/3) directly, where it has digits to spare.
    if (k <= 1e3)
      CHECK_THAT(weibull, WithinRel(std::tgamma(1 + 1 / (3 * k)) / std::cbrt(std::tgamma(1 + 1 / k)), 1e-13));
    const double gamma = stiffness_factor(GammaLaw(k, 1.0 / k));
    CHECK(gamma > 0.0);
    CHECK(gamma <= 1.0);
    const double lognormal = stiffness_factor(LognormalLaw(0.0, 1.0 / k));
    CHECK(lognormal > 0.0);
    CHECK(lognormal <= 1.0);
  }
}
