// Unequal spheres in the closed form (SPEC 9, theory/size_moments.hpp): the average strain from
// the size moments against the contact sums written out over a made network, the identities
// for identical spheres, and the pair rule's moments for two sizes written out by hand.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/theory/hertz_mindlin.hpp"
#include "granmod/theory/prediction.hpp"
#include "granmod/theory/size_moments.hpp"

using namespace granmod::theory;
using Catch::Matchers::WithinRel;

TEST_CASE("identical spheres have size factor 1 and the closed form's mean force", "[theory][sizes]") {
  for (double d : {1e-6, 2e-4, 0.03}) {
    const auto m = ContactSizeMoments::identical(d);
    CHECK_THAT(m.size_factor(), WithinRel(1.0, 1e-14));
    CHECK_THAT(contact_size_moments({{d, 3.0}}).size_factor(), WithinRel(1.0, 1e-14));
    // SPEC 3: Pbar = pi d^2 p0 / (Z phi).
    CHECK_THAT(m.mean_normal_force(6.0, 0.64, 1e5), WithinRel(std::numbers::pi * d * d * 1e5 / (6.0 * 0.64), 1e-14));
  }
  CHECK_THROWS_AS(contact_size_moments({}), granmod::InvalidArgument);
  CHECK_THROWS_AS(contact_size_moments({{-1e-4, 1.0}}), granmod::InvalidArgument);
  CHECK_THROWS_AS(contact_size_moments({{1e-4, 0.0}}), granmod::InvalidArgument);
}

TEST_CASE("the average strain of unequal spheres equals the contact sums over a made network", "[theory][sizes]") {
  // N spheres of three sizes, random contacts among them, every contact at the same force P
  // (the theory's one force law, uniform); V from phi. The exact average strain (SPEC 9):
  // bulk = sum K_N l^2 / (9 V), shear = sum (2 K_N + 3 K_T) l^2 / (30 V), p = sum P l / (3 V).
  const Material glass = Material::glass();
  const double diameters[] = {1.2e-4, 2e-4, 3.1e-4};
  std::mt19937_64 random(7);
  std::vector<double> d;
  for (int i = 0; i < 300; ++i) d.push_back(diameters[random() % 3]);
  const double phi = 0.63, force = 2e-3;
  double solid = 0, bulk_sum = 0, shear_sum = 0, virial = 0;
  for (double di : d) solid += std::numbers::pi * di * di * di / 6;
  const double volume = solid / phi;
  ContactSizeSums sums;
  for (double di : d) sums.add_particle(di);
  const int contacts = 1000;
  for (int c = 0; c < contacts; ++c) {
    const double a = d[random() % d.size()], b = d[random() % d.size()];
    const auto pair = with_radii(identical_spheres(glass), a / 2, b / 2);
    const double overlap = overlap_for_normal_force(pair, force);
    const double l = (a + b) / 2;
    bulk_sum += normal_stiffness(pair, overlap) * l * l;
    shear_sum += (2 * normal_stiffness(pair, overlap) + 3 * tangential_stiffness(pair, overlap)) * l * l;
    virial += force * l;
    sums.add_contact(a, b);
  }
  const double z = 2.0 * contacts / static_cast<double>(d.size());
  PredictionRequest request;
  request.packing = PackingState::counting_every_particle(z, phi);
  request.pressure = virial / (3 * volume);
  request.forces = ForceAverage::uniform();
  request.sizes = sums.moments();
  const Prediction p = predict(request);
  CHECK_THAT(p.average_strain.bulk, WithinRel(bulk_sum / (9 * volume), 1e-12));
  CHECK_THAT(p.average_strain.shear, WithinRel(shear_sum / (30 * volume), 1e-12));
  CHECK_THAT(p.mean_normal_force, WithinRel(force, 1e-12));
  // The pair fluctuation keeps its ratio to the average strain, and normalised moduli stay
  // functions of Z alone.
  request.sizes.reset();
  const Prediction identical = predict(request);
  CHECK_THAT(p.fluctuation.bulk / p.average_strain.bulk,
             WithinRel(identical.fluctuation.bulk / identical.average_strain.bulk, 1e-13));
  CHECK_THAT(p.normalised.average_strain.bulk, WithinRel(z / 3, 1e-13));
  CHECK(p.size_factor != 1.0);
  CHECK(identical.size_factor == 1.0);
}

TEST_CASE("two sizes: the pair rule n_a n_b l^2 written out", "[theory][sizes]") {
  const double small = 1e-4, large = 2.5e-4, x = 0.3;  // number fraction of the large
  const auto m = contact_size_moments({{small, 1 - x}, {large, x}});
  // The three kinds of contact, weights n_a n_b l^2 (the mixed pair twice).
  const double l_ss = small, l_ll = large, l_sl = (small + large) / 2;
  const double w_ss = (1 - x) * (1 - x) * l_ss * l_ss, w_ll = x * x * l_ll * l_ll, w_sl = 2 * x * (1 - x) * l_sl * l_sl;
  const double total = w_ss + w_ll + w_sl;
  const double r_ss = small / 4, r_ll = large / 4, r_sl = (small / 2) * (large / 2) / l_sl;
  CHECK_THAT(m.mean_branch_length, WithinRel((w_ss * l_ss + w_ll * l_ll + w_sl * l_sl) / total, 1e-14));
  CHECK_THAT(m.mean_stiffness_lever,
             WithinRel((w_ss * std::cbrt(r_ss) * l_ss * l_ss + w_ll * std::cbrt(r_ll) * l_ll * l_ll +
                        w_sl * std::cbrt(r_sl) * l_sl * l_sl) /
                           total,
                       1e-14));
  CHECK_THAT(m.mean_cubed_diameter, WithinRel((1 - x) * small * small * small + x * large * large * large, 1e-14));
}
