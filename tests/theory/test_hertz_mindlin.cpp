// Contact law (SPEC 1): every derived constant against hand-computed numbers, apart from any
// trajectory test (the CabanaPD lesson in STYLE.md).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "granmod/base/errors.hpp"
#include "granmod/theory/hertz_mindlin.hpp"

using namespace granmod::theory;
using Catch::Matchers::WithinRel;

TEST_CASE("identical glass spheres have the hand-computed pair constants", "[theory][hertz]") {
  const auto pair = identical_spheres(Material::glass());
  // E* = mu/(1-nu) = 29e9/0.8; G* = mu/(2(2-nu)) = 29e9/3.6; R* = d/4 = 5e-5 m.
  CHECK_THAT(pair.effective_modulus, WithinRel(3.625e10, 1e-15));
  CHECK_THAT(pair.effective_shear_modulus, WithinRel(29e9 / 3.6, 1e-15));
  CHECK_THAT(pair.effective_radius, WithinRel(5e-5, 1e-15));
}

TEST_CASE("force and stiffnesses at 1 um overlap match SPEC 1 by hand", "[theory][hertz]") {
  const auto pair = identical_spheres(Material::glass());
  const double overlap = 1e-6;
  // P = (2/3) mu d^1/2 delta^3/2 / (1-nu), K_N = mu d^1/2 delta^1/2/(1-nu),
  // K_T = 2 mu d^1/2 delta^1/2/(2-nu), evaluated by hand for mu = 29 GPa, nu = 0.2, d = 0.2 mm.
  CHECK_THAT(normal_force(pair, overlap), WithinRel(0.3417682775734979, 1e-14));
  CHECK_THAT(normal_stiffness(pair, overlap), WithinRel(512652.416360247, 1e-14));
  CHECK_THAT(tangential_stiffness(pair, overlap), WithinRel(455691.036764664, 1e-14));
  CHECK_THAT(tangential_stiffness(pair, overlap) / normal_stiffness(pair, overlap), WithinRel(1.6 / 1.8, 1e-15));
  CHECK_THAT(tangential_to_normal_stiffness_ratio(0.2), WithinRel(1.6 / 1.8, 1e-15));
}

TEST_CASE("contact_response equals the separate functions", "[theory][hertz]") {
  const auto pair = identical_spheres(Material::glass());
  const auto response = contact_response(pair, 3e-7);
  CHECK_THAT(response.normal_force, WithinRel(normal_force(pair, 3e-7), 1e-15));
  CHECK_THAT(response.normal_stiffness, WithinRel(normal_stiffness(pair, 3e-7), 1e-15));
  CHECK_THAT(response.tangential_stiffness, WithinRel(tangential_stiffness(pair, 3e-7), 1e-15));
}

TEST_CASE("overlap from force inverts the Hertz law", "[theory][hertz]") {
  const auto pair = identical_spheres(Material(1e6, 0.45, 1e-3));
  for (double overlap : {1e-12, 1e-9, 1e-6, 1e-4}) {
    CHECK_THAT(overlap_for_normal_force(pair, normal_force(pair, overlap)), WithinRel(overlap, 1e-14));
  }
  CHECK(overlap_for_normal_force(pair, 0.0) == 0.0);
}

TEST_CASE("K_N is dP/ddelta and P is dE/ddelta", "[theory][hertz]") {
  const auto pair = identical_spheres(Material::glass());
  const double overlap = 2e-6;
  const double h = overlap * 1e-4;
  // Central differences: error O(h^2) relative ~ 1e-8.
  const double dforce = (normal_force(pair, overlap + h) - normal_force(pair, overlap - h)) / (2 * h);
  const double denergy =
      (normal_elastic_energy(pair, overlap + h) - normal_elastic_energy(pair, overlap - h)) / (2 * h);
  CHECK_THAT(normal_stiffness(pair, overlap), WithinRel(dforce, 1e-8));
  CHECK_THAT(normal_force(pair, overlap), WithinRel(denergy, 1e-8));
}

TEST_CASE("stiffness ratio reaches its limits as nu -> 0 and nu -> 0.5", "[theory][hertz]") {
  CHECK_THAT(tangential_to_normal_stiffness_ratio(1e-12), WithinRel(1.0, 1e-11));
  CHECK_THAT(tangential_to_normal_stiffness_ratio(0.5 - 1e-12), WithinRel(2.0 / 3.0, 1e-11));
}

TEST_CASE("material parameters are validated where they are made", "[theory][material]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(Material(0.0, 0.2, 1e-3), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(-1.0, 0.2, 1e-3), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(nan, 0.2, 1e-3), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(inf, 0.2, 1e-3), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(1e9, 0.5, 1e-3), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(1e9, -1.0, 1e-3), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(1e9, nan, 1e-3), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(1e9, 0.2, 0.0), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(1e9, 0.2, -1e-3), granmod::InvalidArgument);
  CHECK_THROWS_AS(Material(1e9, 0.2, inf), granmod::InvalidArgument);
  CHECK_THROWS_WITH(Material(1e9, 0.7, 1e-3), Catch::Contains("Poisson") && Catch::Contains("(-1, 0.5)"));
  CHECK_NOTHROW(Material(1e9, 0.4999, 1e-6));
  CHECK_NOTHROW(Material(1e9, -0.9999, 1.0));
}
