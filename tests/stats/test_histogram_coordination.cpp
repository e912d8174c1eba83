// Histograms, coordination numbers and rattlers, on cases small enough to count by hand.
#include <catch2/catch.hpp>
#include <cmath>

#include "granmod/base/errors.hpp"
#include "granmod/stats/coordination.hpp"
#include "granmod/stats/histogram.hpp"

using namespace granmod::stats;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("linear histogram: hand counts and unit area", "[stats][histogram]") {
  const std::vector<double> values{0.1, 0.2, 0.6, 1.1, 1.9, 2.0};
  const auto bins = histogram(values, 4, Binning::linear);  // width 0.5 on [0, 2]
  REQUIRE(bins.size() == 4);
  CHECK(bins[0].count == 2);
  CHECK(bins[1].count == 1);
  CHECK(bins[2].count == 1);
  CHECK(bins[3].count == 2);  // last bin closed: 2.0 counts
  CHECK_THAT(bins[0].density, WithinRel(2.0 / (6 * 0.5), 1e-15));
  double area = 0.0;
  for (const auto& bin : bins) area += bin.density * (bin.right - bin.left);
  CHECK_THAT(area, WithinRel(1.0, 1e-14));
}

TEST_CASE("logarithmic histogram: equal ratios and geometric centres", "[stats][histogram]") {
  const std::vector<double> values{0.01, 0.05, 0.1, 1.0, 5.0, 10.0};
  const auto bins = histogram(values, 3, Binning::logarithmic);  // decades 0.01-0.1-1-10
  CHECK_THAT(bins[0].right, WithinRel(0.1, 1e-14));
  CHECK_THAT(bins[1].center, WithinRel(std::sqrt(0.1), 1e-14));
  CHECK(bins[0].count == 2);
  CHECK(bins[1].count == 1);
  CHECK(bins[2].count == 3);
  CHECK_THROWS_AS(histogram(std::vector<double>{1.0, 1.0}, 3, Binning::logarithmic), granmod::InvalidArgument);
  CHECK_THROWS_AS(histogram(values, 0, Binning::linear), granmod::InvalidArgument);
}

TEST_CASE("a pendant particle and an isolated one are rattlers", "[stats][coordination]") {
  // Triangle 0-1-2, particle 3 hangs on 0, particle 4 touches nothing.
  const std::vector<ContactPair> contacts{{0, 1, 1.0}, {1, 2, 1.0}, {2, 0, 1.0}, {3, 0, 1.0}};
  const auto stats = coordination(5, contacts);
  CHECK_THAT(stats.z, WithinRel(8.0 / 5.0, 1e-15));
  CHECK(stats.rattlers == 2);
  CHECK_THAT(stats.rattler_fraction, WithinRel(0.4, 1e-15));
  CHECK_THAT(stats.z_star, WithinRel(2.0, 1e-15));
  CHECK(stats.is_rattler[3]);
  CHECK(stats.is_rattler[4]);
  // P(z) over all five: z = 0, 1, 2, 2, 3.
  REQUIRE(stats.all_particles.probability.size() == 4);
  CHECK_THAT(stats.all_particles.probability[2], WithinRel(0.4, 1e-15));
  CHECK_THAT(stats.all_particles.mean, WithinRel(1.6, 1e-15));
  CHECK_THAT(stats.all_particles.rms_deviation, WithinRel(std::sqrt((2.56 + 0.36 + 0.16 * 2 + 1.96) / 5), 1e-14));
  CHECK_THAT(stats.without_rattlers.rms_deviation, WithinAbs(0.0, 1e-15));
}

TEST_CASE("removal cascades along a chain", "[stats][coordination]") {
  const std::vector<ContactPair> chain{{0, 1, 1.0}, {1, 2, 1.0}, {2, 3, 1.0}};
  const auto stats = coordination(4, chain);
  CHECK(stats.rattlers == 4);
  CHECK(stats.z_star == 0.0);
  CHECK_THAT(stats.z, WithinRel(1.5, 1e-15));
}

TEST_CASE("frictionless rattlers need four contacts, force-free contacts do not count", "[stats][coordination]") {
  // Complete graph on 5 particles (each has 4 contacts), particle 5 with 3 contacts to it,
  // and one force-free contact 5-6.
  std::vector<ContactPair> contacts;
  for (std::size_t i = 0; i < 5; ++i) {
    for (std::size_t j = i + 1; j < 5; ++j) contacts.push_back({i, j, 1.0});
  }
  contacts.push_back({5, 0, 1.0});
  contacts.push_back({5, 1, 1.0});
  contacts.push_back({5, 2, 1.0});
  contacts.push_back({5, 6, 0.0});
  CoordinationOptions frictionless;
  frictionless.friction = ContactFriction::frictionless;
  const auto smooth = coordination(7, contacts, frictionless);
  CHECK(smooth.force_carrying_contacts == 13);
  CHECK(smooth.rattlers == 2);  // 5 (three contacts) and 6 (none carrying force)
  CHECK_THAT(smooth.z_star, WithinRel(4.0, 1e-15));
  const auto rough = coordination(7, contacts);
  CHECK(rough.rattlers == 1);
  CHECK_THAT(rough.z_star, WithinRel(2.0 * 13 / 6, 1e-15));
}

TEST_CASE("bad contact lists are refused", "[stats][coordination]") {
  CHECK_THROWS_AS(coordination(0, std::vector<ContactPair>{}), granmod::InvalidArgument);
  CHECK_THROWS_AS(coordination(2, std::vector<ContactPair>{{0, 2, 1.0}}), granmod::InvalidArgument);
  CHECK_THROWS_AS(coordination(2, std::vector<ContactPair>{{1, 1, 1.0}}), granmod::InvalidArgument);
  CHECK_THROWS_AS(coordination(2, std::vector<ContactPair>{{0, 1, std::nan("")}}), granmod::InvalidArgument);
}
