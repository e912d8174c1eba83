// Pair-fluctuation polynomials (SPEC 4): hand-evaluated brackets, the sign correction, the
// Z = 22/3 limit and the enforced range.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "granmod/base/errors.hpp"
#include "granmod/theory/fluctuation.hpp"

using namespace granmod::theory;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("brackets at Z = 4 equal their hand-evaluated values", "[theory][fluctuation]") {
  // 11.2 + 14.5/64 - 38/16 + 33.6/4 - 12.7, and likewise for eq. 6 (exact in binary fractions).
  CHECK_THAT(bulk_bracket(4.0, BulkBracket::corrected), WithinRel(4.7515625, 1e-14));
  CHECK_THAT(shear_normal_bracket(4.0), WithinRel(2.9609375, 1e-14));
  CHECK_THAT(shear_tangential_bracket(4.0), WithinRel(3.9265625, 1e-13));
}

TEST_CASE("the printed bulk bracket is the corrected one with four signs flipped", "[theory][fluctuation]") {
  // corrected + printed = 2 x (-12.7) for every Z, since only the constant keeps its sign.
  for (double z = 4.0; z <= 22.0 / 3.0; z += 0.125) {
    CHECK_THAT(bulk_bracket(z, BulkBracket::corrected) + bulk_bracket(z, BulkBracket::printed),
               WithinAbs(-25.4, 1e-12));
    CHECK(bulk_bracket(z, BulkBracket::printed) < 0.0);
    CHECK(bulk_bracket(z, BulkBracket::corrected) > 0.0);
    CHECK(shear_normal_bracket(z) > 0.0);
    CHECK(shear_tangential_bracket(z) > 0.0);
  }
}

TEST_CASE("at Z = 22/3 the brackets approach the average-strain values", "[theory][fluctuation]") {
  const double z = 22.0 / 3.0;
  CHECK(std::abs(bulk_bracket(z, BulkBracket::corrected) / (5 * z / 3) - 1) < 0.04);
  CHECK(std::abs(shear_normal_bracket(z) / z - 1) < 0.02);
  // SPEC 4 rounds this one to "6 %"; the polynomial gives 6.02 %.
  CHECK(std::abs(shear_tangential_bracket(z) / (5 * z / 2) - 1) < 0.061);
}

TEST_CASE("equal stiffnesses leave only the tangential shear bracket", "[theory][fluctuation]") {
  const auto m = pair_fluctuation_moduli_unchecked(5.0, 0.6, 1e-3, 1e5, 1e5, BulkBracket::corrected);
  CHECK_THAT(m.shear, WithinRel(0.6 * 1e5 / (5 * std::numbers::pi * 1e-3) * shear_tangential_bracket(5.0), 1e-14));
}

TEST_CASE("the fitted range [4, 22/3] is enforced unless extrapolation is allowed", "[theory][fluctuation]") {
  auto at = [](double z, Extrapolation e) {
    return pair_fluctuation_moduli(z, 0.64, 2e-4, 1e5, 8e4, BulkBracket::corrected, e);
  };
  CHECK_NOTHROW(at(4.0, Extrapolation::refuse));
  CHECK_NOTHROW(at(22.0 / 3.0, Extrapolation::refuse));
  CHECK(at(22.0 / 3.0, Extrapolation::refuse).warnings.empty());
  CHECK_THROWS_AS(at(3.99, Extrapolation::refuse), granmod::InvalidArgument);
  CHECK_THROWS_WITH(at(7.4, Extrapolation::refuse), Catch::Contains("[4, 22/3]"));
  const auto outside = at(9.0, Extrapolation::allow);
  REQUIRE(outside.warnings.size() == 1);
  CHECK_THAT(outside.warnings[0], Catch::Contains("extrapolation"));
  CHECK_THROWS_AS(at(0.0, Extrapolation::allow), granmod::InvalidArgument);
}

TEST_CASE("the printed bracket carries a warning and a negative bulk modulus", "[theory][fluctuation]") {
  const auto m = pair_fluctuation_moduli(6.0, 0.64, 2e-4, 1e5, 8e4, BulkBracket::printed, Extrapolation::refuse);
  CHECK(m.moduli.bulk < 0.0);
  CHECK(m.warnings.size() == 2);  // printed form, non-positive bulk
}
