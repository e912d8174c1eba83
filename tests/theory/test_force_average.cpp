// Stiffness factor <f^(1/3)> (SPEC 3): quadrature against the closed forms to 1e-10 relative.
#include <boost/math/special_functions/gamma.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/theory/force_average.hpp"

using namespace granmod::theory;
using Catch::Matchers::WithinRel;

TEST_CASE("exponential forces give Gamma(4/3)", "[theory][forces]") {
  // Gamma(4/3) = (1/3) Gamma(1/3) = 0.892979511569249... (Abramowitz & Stegun 6.1).
  CHECK_THAT(stiffness_factor_exponential(), WithinRel(0.8929795115692492, 1e-15));
  const double by_quadrature = stiffness_factor_density([](double f) { return std::exp(-f); });
  CHECK_THAT(by_quadrature, WithinRel(stiffness_factor_exponential(), 1e-10));
}

TEST_CASE("the factor does not depend on the force scale or normalisation", "[theory][forces]") {
  const double pbar = 3.7e-3;  // N
  const double scaled = stiffness_factor_density([pbar](double p) { return 42.0 * std::exp(-p / pbar); });
  CHECK_THAT(scaled, WithinRel(stiffness_factor_exponential(), 1e-10));
}

TEST_CASE("gamma shape k: closed form, quadrature and limits", "[theory][forces]") {
  CHECK_THAT(stiffness_factor_gamma(1.0), WithinRel(stiffness_factor_exponential(), 1e-15));
  for (double k : {0.5, 2.0, 3.7, 10.0}) {
    // Gamma density of shape k and mean 1: f^(k-1) exp(-k f), normalisation left to the code.
    const double by_quadrature =
        stiffness_factor_density([k](double f) { return std::pow(f, k - 1.0) * std::exp(-k * f); });
    CHECK_THAT(by_quadrature, WithinRel(stiffness_factor_gamma(k), 1e-10));
  }
  // Shape 2 by hand: Gamma(7/3)/(Gamma(2) 2^(1/3)) = (4/3)(1/3) Gamma(1/3) / 2^(1/3).
  CHECK_THAT(stiffness_factor_gamma(2.0), WithinRel(4.0 / 9.0 * std::tgamma(1.0 / 3.0) / std::cbrt(2.0), 1e-14));
  // Narrow distributions approach uniform forces; Gamma(k) alone would overflow here.
  CHECK_THAT(stiffness_factor_gamma(1e6), WithinRel(1.0, 1e-6));
  CHECK(std::isfinite(stiffness_factor_gamma(500.0)));
  CHECK(stiffness_factor_gamma(500.0) < 1.0);
  CHECK_THROWS_AS(stiffness_factor_gamma(0.0), granmod::InvalidArgument);
  CHECK_THROWS_AS(stiffness_factor_gamma(std::numeric_limits<double>::quiet_NaN()), granmod::InvalidArgument);
}

TEST_CASE("gamma shape k: right to 1e-14 relative from k = 1e-3 to the largest double", "[theory][forces]") {
  // Gamma(k + 1/3) / (Gamma(k) k^(1/3)) at 400 digits, by mpmath 1.2.1:
  //   mp.dps = 400; exp(loggamma(k + mpf(1)/3) - loggamma(k) - log(k)/3)
  // The shape as a decimal string there; each double below is within 1e-16 of it, which moves
  // s by less than 1e-20 relative.
  struct Reference {
    double shape;
    double factor;
  };
  const Reference references[] = {{1e-3, 0.026721143365338545331},
                                  {0.01, 0.12125893650425744289},
                                  {0.1, 0.46299839101241262849},
                                  {0.5, 0.80238057487533070945},
                                  {3, 0.96313375217214085744},
                                  {10, 0.98889350391624457488},
                                  {29.999, 0.996296342839081498},
                                  {30, 0.99629646628296780893},
                                  {31, 0.99641592465357352014},
                                  {100, 0.9988888934668203946},
                                  {1000, 0.99988888889346192015},
                                  {1e4, 0.99998888888889346142},
                                  {1e6, 0.99999988888888888889},
                                  {1e9, 0.99999999988888888889},
                                  {1e12, 0.99999999999988888889},
                                  {1e14, 0.99999999999999888889},
                                  {1e16, 0.99999999999999998889},
                                  {1e20, 1.0},
                                  {1e50, 1.0},
                                  {1e100, 1.0},
                                  {1e300, 1.0},
                                  {1.7e308, 1.0}};
  for (const auto& reference : references) {
    INFO("k = " << reference.shape);
    CHECK_THAT(stiffness_factor_gamma(reference.shape), WithinRel(reference.factor, 1e-14));
    CHECK(stiffness_factor_gamma(reference.shape) <= 1.0);
  }
  // The two forms meet at the switch: one ulp below it the exact form (its k + 1/3 rounds by
  // up to ulp(30)/2, 6e-15 in s), at it the series.
  const double below = std::nextafter(smallest_asymptotic_gamma_shape, 0.0);
  CHECK_THAT(stiffness_factor_gamma(below), WithinRel(stiffness_factor_gamma(smallest_asymptotic_gamma_shape), 1e-14));
  // The series' leading term: 1 - s -> 1/(9k).
  CHECK_THAT(1.0 - stiffness_factor_gamma(1e8), WithinRel(1.0 / 9e8, 1e-7));
  CHECK_THROWS_AS(stiffness_factor_gamma(std::numeric_limits<double>::infinity()), granmod::InvalidArgument);
}

TEST_CASE("half-normal forces: quadrature against moments of the normal law", "[theory][forces]") {
  // w ~ exp(-P^2/2): <P^a> = 2^(a/2) Gamma((a+1)/2) / Gamma(1/2).
  auto moment = [](double a) { return std::pow(2.0, a / 2) * std::tgamma((a + 1) / 2) / std::sqrt(std::numbers::pi); };
  const double expected = moment(1.0 / 3.0) / std::cbrt(moment(1.0));
  CHECK_THAT(stiffness_factor_density([](double p) { return std::exp(-p * p / 2); }), WithinRel(expected, 1e-10));
}

TEST_CASE("bad densities are refused, never a silent NaN", "[theory][forces]") {
  CHECK_THROWS_AS(stiffness_factor_density([](double) { return 0.0; }), granmod::InvalidArgument);
  CHECK_THROWS_AS(stiffness_factor_density([](double f) { return -std::exp(-f); }), granmod::InvalidArgument);
  CHECK_THROWS_AS(stiffness_factor_density([](double f) { return f < 1 ? std::nan("") : std::exp(-f); }),
                  granmod::InvalidArgument);
  CHECK_THROWS_AS(stiffness_factor_density({}), granmod::InvalidArgument);
}

TEST_CASE("sample factor: exact cases, Jensen bound and a seeded exponential sample", "[theory][forces]") {
  const std::vector<double> equal(7, 2.5e-3);
  CHECK_THAT(stiffness_factor_sample(equal), WithinRel(1.0, 1e-15));
  // Two forces 0 and 2: mean 1, <f^(1/3)> = 2^(1/3)/2.
  const std::vector<double> two{0.0, 2.0};
  CHECK_THAT(stiffness_factor_sample(two), WithinRel(std::cbrt(2.0) / 2.0, 1e-15));

  std::mt19937_64 engine(20261212);
  std::exponential_distribution<double> exponential(1.0);
  std::vector<double> sample(400000);
  for (auto& force : sample) force = exponential(engine);
  const double factor = stiffness_factor_sample(sample);
  CHECK(factor <= 1.0);
  // Standard errors: mean(f^(1/3)) sqrt(Gamma(5/3) - Gamma(4/3)^2)/sqrt(n) ~ 0.32/632 ~ 5e-4, the
  // cube root of the mean ~ (1/632)/3 ~ 5e-4; 4e-3 is several sigma of their sum.
  CHECK(std::abs(factor - stiffness_factor_exponential()) < 4e-3);
}

TEST_CASE("ten million equal forces keep full accuracy", "[theory][forces]") {
  const std::vector<double> many(10'000'000, 0.1);
  CHECK_THAT(stiffness_factor_sample(many), WithinRel(1.0, 1e-14));
}

TEST_CASE("bad samples are refused with the index", "[theory][forces]") {
  CHECK_THROWS_AS(stiffness_factor_sample(std::vector<double>{}), granmod::InvalidArgument);
  CHECK_THROWS_AS(stiffness_factor_sample(std::vector<double>{0.0, 0.0}), granmod::InvalidArgument);
  CHECK_THROWS_WITH(stiffness_factor_sample(std::vector<double>{1.0, -1.0}), Catch::Contains("index 1"));
  CHECK_THROWS_AS(stiffness_factor_sample(std::vector<double>{1.0, std::nan("")}), granmod::InvalidArgument);
  CHECK_THROWS_AS(ForceAverage::from_factor("x", 1.2), granmod::InvalidArgument);
  CHECK_THROWS_AS(ForceAverage::from_factor("x", 0.0), granmod::InvalidArgument);
}

TEST_CASE("the force law's text, as the command line and Python spell it", "[theory][forces]") {
  CHECK(parse_force_average("exponential").stiffness_factor == stiffness_factor_exponential());
  CHECK(parse_force_average("uniform").stiffness_factor == 1.0);
  CHECK(parse_force_average("gamma:2").stiffness_factor == stiffness_factor_gamma(2.0));
  CHECK(parse_force_average("gamma:1e300").stiffness_factor == 1.0);
  CHECK(parse_force_average("factor:0.9").stiffness_factor == 0.9);
  CHECK(parse_force_average("factor:0.9").name == "factor:0.9");
  CHECK_THROWS_WITH(parse_force_average("weibull"), Catch::Contains("must be exponential, uniform"));
  CHECK_THROWS_WITH(parse_force_average("gamma:abc"), Catch::Contains("gamma: 'abc' is not a number"));
  CHECK_THROWS_WITH(parse_force_average("gamma:"), Catch::Contains("is not a number"));
  CHECK_THROWS_WITH(parse_force_average("gamma:2x"), Catch::Contains("is not a number"));
  CHECK_THROWS_WITH(parse_force_average("gamma:-1"), Catch::Contains("gamma shape"));
  CHECK_THROWS_WITH(parse_force_average("factor:1.5"), Catch::Contains("(0, 1]"));
}
