// zeta and chi (SPEC 5) on hand-built R, F, B states.
#include <catch2/catch.hpp>
#include <cmath>

#include "granmod/base/errors.hpp"
#include "granmod/stats/irreversibility.hpp"

using namespace granmod::stats;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

ContactState contact(std::size_t i, std::size_t j, double u, double f) { return {i, j, {u, 0.0, 0.0}, {0.0, f, 0.0}}; }

}  // namespace

TEST_CASE("a perfectly elastic cycle gives zeta = chi = 0, a stuck one gives 1", "[stats][irreversibility]") {
  const std::vector<ContactState> r{contact(0, 1, 0.0, 1.0), contact(1, 2, 0.0, 2.0)};
  const std::vector<ContactState> f{contact(0, 1, 1e-9, 1.1), contact(2, 1, 2e-9, 2.3)};
  const auto elastic = irreversibility(r, f, r);
  CHECK(elastic.zeta.mean_ratio == 0.0);
  CHECK(elastic.chi.ratio_of_sums == 0.0);
  CHECK(elastic.matched == 2);  // (2, 1) matches (1, 2)
  const auto stuck = irreversibility(r, f, f);
  CHECK_THAT(stuck.zeta.mean_ratio, WithinRel(1.0, 1e-15));
  CHECK_THAT(stuck.chi.mean_ratio, WithinRel(1.0, 1e-15));
}

TEST_CASE("mean of ratios and ratio of sums differ as they should", "[stats][irreversibility]") {
  const std::vector<ContactState> r{contact(0, 1, 0.0, 0.0), contact(1, 2, 0.0, 0.0)};
  const std::vector<ContactState> f{contact(0, 1, 1.0, 1.0), contact(1, 2, 3.0, 3.0)};
  const std::vector<ContactState> b{contact(0, 1, 0.5, 0.1), contact(1, 2, 0.3, 0.3)};
  const auto result = irreversibility(r, f, b);
  CHECK_THAT(result.zeta.mean_ratio, WithinRel((0.5 + 0.1) / 2, 1e-15));
  CHECK_THAT(result.zeta.ratio_of_sums, WithinRel(0.8 / 4.0, 1e-15));
  CHECK_THAT(result.chi.mean_ratio, WithinRel((0.1 + 0.1) / 2, 1e-15));
}

TEST_CASE("gained, lost and floored contacts are counted and left out", "[stats][irreversibility]") {
  const std::vector<ContactState> r{contact(0, 1, 0.0, 1.0), contact(1, 2, 0.0, 1.0), contact(2, 3, 0.0, 1.0)};
  // (2, 3) is lost in F; (3, 4) is gained in B; (1, 2) does not move forward.
  const std::vector<ContactState> f{contact(0, 1, 1.0, 2.0), contact(1, 2, 0.0, 1.0)};
  const std::vector<ContactState> b{contact(0, 1, 0.2, 1.4), contact(1, 2, 0.0, 1.0), contact(2, 3, 0.0, 1.0),
                                    contact(3, 4, 0.0, 1.0)};
  const auto result = irreversibility(r, f, b);
  CHECK(result.reference == 3);
  CHECK(result.lost == 1);
  CHECK(result.gained == 1);
  CHECK(result.matched == 2);
  CHECK(result.zeta.used == 1);
  CHECK(result.zeta.left_out == 1);
  CHECK_THAT(result.zeta.mean_ratio, WithinRel(0.2, 1e-14));
  CHECK_THAT(result.chi.mean_ratio, WithinRel(0.4, 1e-14));
  CHECK_THAT(result.zeta.floor, WithinRel(1e-3 * 0.5, 1e-14));
}

TEST_CASE("each matched contact's own ratios, NaN below the floor, only when asked", "[stats][irreversibility]") {
  const std::vector<ContactState> r{contact(0, 1, 0.0, 1.0), contact(2, 1, 0.0, 1.0), contact(2, 3, 0.0, 1.0)};
  const std::vector<ContactState> f{contact(0, 1, 1.0, 2.0), contact(1, 2, 0.0, 1.0)};
  const std::vector<ContactState> b{contact(0, 1, 0.2, 1.4), contact(1, 2, 0.0, 1.0), contact(2, 3, 0.0, 1.0)};
  CHECK(irreversibility(r, f, b).contacts.empty());
  IrreversibilityOptions options;
  options.per_contact = true;
  const auto result = irreversibility(r, f, b, options);
  REQUIRE(result.contacts.size() == 2);  // (2, 3) is not in F
  CHECK(result.contacts[0].first == 0);
  CHECK(result.contacts[0].second == 1);
  CHECK_THAT(result.contacts[0].zeta, WithinRel(0.2, 1e-14));  // |0.2 - 0| / |1 - 0|
  CHECK_THAT(result.contacts[0].chi, WithinRel(0.4, 1e-14));   // |1.4 - 1| / |2 - 1|
  CHECK(result.contacts[1].first == 1);                        // (2, 1) named low id first
  CHECK(result.contacts[1].second == 2);
  CHECK(std::isnan(result.contacts[1].zeta));  // did not move forward: below the floor
  CHECK(std::isnan(result.contacts[1].chi));
}

TEST_CASE("bad states are refused", "[stats][irreversibility]") {
  const std::vector<ContactState> r{contact(0, 1, 0.0, 1.0), contact(1, 0, 0.0, 1.0)};
  const std::vector<ContactState> ok{contact(0, 1, 1.0, 1.0)};
  CHECK_THROWS_WITH(irreversibility(r, ok, ok), Catch::Contains("twice"));
  const std::vector<ContactState> other{contact(5, 6, 1.0, 1.0)};
  CHECK_THROWS_AS(irreversibility(ok, other, other), NoPersistentContact);
  const std::vector<ContactState> nan_state{contact(0, 1, std::nan(""), 1.0)};
  CHECK_THROWS_AS(irreversibility(ok, nan_state, ok), granmod::InvalidArgument);
}
