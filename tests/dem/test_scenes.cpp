// Scenes of other materials and sizes (issue 43): the size distributions against their closed
// forms, the random gas of unequal spheres free of overlaps, a packing of two sizes, and the
// frictionless preparation's scale invariance (it depends on the material and p0 only through
// E* / p0: a material 2^k as stiff packed at 2^k p0 is the same packing).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>

#include "granmod/base/errors.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/ladder.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/materials.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/dem/sizes.hpp"

using namespace granmod::dem;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

double mean_of(const std::vector<double>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double variance_of(const std::vector<double>& values) {
  const double mean = mean_of(values);
  double sum = 0.0;
  for (const double v : values) sum += (v - mean) * (v - mean);
  return sum / static_cast<double>(values.size() - 1);
}

std::vector<double> diameters(const SizeDistribution& sizes, std::size_t n, std::uint64_t seed) {
  std::vector<double> d = draw_radii(sizes, n, seed);
  for (double& x : d) x *= 2;
  return d;
}

}  // namespace

TEST_CASE("two sizes: round(x n) large spheres and the number mean asked for", "[dem][scene]") {
  SizeDistribution sizes;
  sizes.kind = SizeKind::two;
  sizes.mean_diameter = 2e-4;
  sizes.size_ratio = 3;
  sizes.large_fraction = 0.3;
  const auto d = diameters(sizes, 1001, 1);
  // d_s (1 - x) + 3 d_s x = D: d_s = D / 1.6.
  const double small = 2e-4 / 1.6;
  const auto large = std::count_if(d.begin(), d.end(), [&](double x) { return x > 2 * small; });
  CHECK(large == 300);  // round(0.3 x 1001) = round(300.3)
  for (const double x : d) CHECK((std::abs(x / small - 1) < 1e-14 || std::abs(x / (3 * small) - 1) < 1e-14));
  CHECK_THAT(smallest_diameter(sizes), WithinRel(small, 1e-15));
  CHECK_THAT(largest_diameter(sizes), WithinRel(3 * small, 1e-15));
  CHECK_THAT(mean_cubed_diameter(sizes), WithinRel((0.7 + 0.3 * 27) * small * small * small, 1e-14));
}

TEST_CASE("uniform sizes: within D (1 -+ W), with the uniform law's mean and variance", "[dem][scene]") {
  SizeDistribution sizes;
  sizes.kind = SizeKind::uniform;
  sizes.width = 0.1;
  const std::size_t n = 40000;
  const auto d = diameters(sizes, n, 7);
  for (const double x : d) CHECK((x >= 1.8e-4 && x <= 2.2e-4));
  const double sd = 0.1 * 2e-4 / std::sqrt(3.0);  // half width w D: variance (w D)^2 / 3
  CHECK_THAT(mean_of(d), WithinAbs(2e-4, 4 * sd / std::sqrt(static_cast<double>(n))));
  CHECK_THAT(variance_of(d), WithinRel(sd * sd, 0.03));
  CHECK(std::is_sorted(d.rbegin(), d.rend()));  // largest first
  CHECK(diameters(sizes, n, 7) == d);
  CHECK(diameters(sizes, n, 8) != d);
}

TEST_CASE("lognormal sizes: the truncated normal law of ln d", "[dem][scene]") {
  SizeDistribution sizes;
  sizes.kind = SizeKind::lognormal;
  sizes.width = 0.25;
  const double sigma = std::sqrt(std::log1p(0.25 * 0.25)), mu = std::log(2e-4) - sigma * sigma / 2;
  const std::size_t n = 40000;
  SECTION("barely truncated: the mean and relative width asked for") {
    sizes.truncation = 4;  // ratio exp(8 sigma) = 7.1; the mass beyond, 6e-5, is below the test's resolution
    const auto d = diameters(sizes, n, 3);
    CHECK_THAT(mean_of(d), WithinRel(2e-4, 4 * 0.25 / std::sqrt(static_cast<double>(n))));
    CHECK_THAT(std::sqrt(variance_of(d)) / mean_of(d), WithinRel(0.25, 0.03));
  }
  SECTION("truncated at one standard deviation: z = (ln d - mu) / sigma has the truncated normal's variance") {
    sizes.truncation = 1;
    std::vector<double> z;
    for (const double x : diameters(sizes, n, 3)) z.push_back((std::log(x) - mu) / sigma);
    for (const double v : z) CHECK(std::abs(v) <= 1 + 1e-12);
    // Var of a standard normal truncated to [-1, 1]: 1 - 2 phi(1) / (2 Phi(1) - 1).
    const double phi = std::exp(-0.5) / std::sqrt(2 * M_PI), mass = std::erf(1 / std::sqrt(2.0));
    CHECK_THAT(mean_of(z), WithinAbs(0.0, 4 * std::sqrt(0.2911 / static_cast<double>(n))));
    CHECK_THAT(variance_of(z), WithinRel(1 - 2 * phi / mass, 0.03));
    CHECK_THAT(smallest_diameter(sizes), WithinRel(std::exp(mu - sigma), 1e-14));
  }
}

TEST_CASE("size fields out of range are named", "[dem][scene]") {
  auto field = [](auto change) {
    SizeDistribution sizes;
    change(sizes);
    const auto error = size_field_error(sizes, 100);
    return error ? error->field : std::string("accepted");
  };
  CHECK(field([](SizeDistribution&) {}) == "accepted");
  CHECK(field([](SizeDistribution& s) { s.mean_diameter = 0; }) == "diameter");
  CHECK(field([](SizeDistribution& s) { s.kind = SizeKind::two, s.size_ratio = 0.5; }) == "size_ratio");
  CHECK(field([](SizeDistribution& s) { s.kind = SizeKind::two, s.size_ratio = 11; }) == "size_ratio");
  CHECK(field([](SizeDistribution& s) { s.kind = SizeKind::two, s.large_fraction = 1.1; }) == "large_fraction");
  CHECK(field([](SizeDistribution& s) { s.kind = SizeKind::uniform, s.width = 1; }) == "size_width");
  // (1 + w) / (1 - w) = 10 at w = 9/11: past it the spread is refused.
  CHECK(field([](SizeDistribution& s) { s.kind = SizeKind::uniform, s.width = 0.82; }) == "size_width");
  CHECK(field([](SizeDistribution& s) { s.kind = SizeKind::lognormal, s.width = 0; }) == "size_width");
  CHECK(field([](SizeDistribution& s) { s.kind = SizeKind::lognormal, s.truncation = 6; }) == "size_truncation");
  CHECK(field([](SizeDistribution& s) { s.kind = SizeKind::listed, s.listed_radii = {1e-4}; }) == "radii");
  CHECK(smallest_packing_of(SizeDistribution{}) == smallest_packing);
  PreparationOptions options;
  options.sizes.kind = SizeKind::two;
  options.sizes.size_ratio = 3;
  options.particles = 20;
  CHECK_THROWS_WITH(validate_preparation_options(options), Contains("n: must be at least"));
}

TEST_CASE("a gas of unequal spheres has no overlaps and the solid fraction asked for", "[dem][scene]") {
  SizeDistribution sizes;
  sizes.kind = SizeKind::two;
  sizes.size_ratio = 3;
  const auto radii = draw_radii(sizes, 300, 5);
  const Scene gas = random_gas(radii, 0.3, 5);
  const auto& p = gas.particles;
  double volume = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    volume += 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
    for (std::size_t j = 0; j < i; ++j) {
      REQUIRE(norm(gas.cell.minimum_image(p.position[j] - p.position[i])) >= p.radius[i] + p.radius[j]);
    }
  }
  CHECK_THAT(volume / gas.cell.volume(), WithinRel(0.3, 1e-12));
  CHECK(p.radius == radii);
}

TEST_CASE("a frictionless packing of two sizes (ratio 3) reaches every tolerance", "[dem][scene][pack]") {
  PreparationOptions options;
  options.particles = 400;
  options.sizes.kind = SizeKind::two;
  options.sizes.size_ratio = 3;
  options.seed = 2;
  const PreparationResult result = prepare_packing(options);
  CHECK(result.converged);
  CHECK(std::abs(result.measurement.pressure - 1e5) / 1e5 <= 1e-3);
  // Isostatic on the backbone, as identical frictionless spheres are (SPEC 5).
  CHECK(result.measurement.coordination.z_star > 6.0);
  CHECK(result.measurement.coordination.z_star < 6.4);
  std::vector<double> radii = result.scene.particles.radius;
  std::sort(radii.begin(), radii.end(), std::greater<>());
  CHECK(radii == draw_radii(options.sizes, 400, 2));
  CHECK(result.scene.material.elastic.diameter() == 2e-4);  // the number mean
  // The theory's backbone share is by volume: the rattlers here are mostly small spheres.
  const PackingTheory theory = packing_theory(result.scene);
  const Engine<HertzMindlinNoSlip> engine(result.scene, {});  // its particles in the theory's order
  const auto& rattler = theory.measurement.coordination.is_rattler;
  double rattlers = 0.0, all = 0.0;
  for (std::size_t i = 0; i < rattler.size(); ++i) {
    const double r = engine.particles().radius[i];
    all += r * r * r;
    if (rattler[i]) rattlers += r * r * r;
  }
  CHECK_THAT(theory.rattler_volume_fraction, WithinRel(rattlers / all, 1e-12));
  CHECK(theory.rattler_volume_fraction < 0.2 * theory.measurement.coordination.rattler_fraction);
  // The closed form takes the backbone's own sizes: its size factor from the backbone's
  // contacts and particles, 4^(1/3) <R*^(1/3) l^2> / (<d^3>^(2/3) <l>^(1/3)) (SPEC 9).
  double levers = 0, lengths = 0, cubes = 0;
  std::size_t backbone_contacts = 0, backbone = 0;
  for (const auto& c : contacts(engine)) {
    if (rattler[c.first] || rattler[c.second]) continue;
    const double ra = engine.particles().radius[c.first], rb = engine.particles().radius[c.second];
    levers += std::cbrt(ra * rb / (ra + rb)) * (ra + rb) * (ra + rb);
    lengths += ra + rb;
    ++backbone_contacts;
  }
  for (std::size_t i = 0; i < rattler.size(); ++i) {
    const double d = 2 * engine.particles().radius[i];
    if (!rattler[i]) cubes += d * d * d, ++backbone;
  }
  const double n_c = static_cast<double>(backbone_contacts), n = static_cast<double>(backbone);
  const double s = std::cbrt(4.0) * (levers / n_c) / (std::cbrt(cubes * cubes / (n * n)) * std::cbrt(lengths / n_c));
  CHECK_THAT(theory.exponential.size_factor, WithinRel(s, 1e-12));
  CHECK(std::abs(s - 1) > 1e-3);  // the backbone is mostly large spheres: s is near 1 here
}

TEST_CASE("size classes: two sizes exactly, uniform and lognormal by their quantiles", "[dem][scene]") {
  SizeDistribution two;
  two.kind = SizeKind::two;
  two.size_ratio = 2;
  two.large_fraction = 0.25;
  const auto classes = size_classes(two);
  REQUIRE(classes.size() == 2);
  CHECK_THAT(0.75 * classes[0].diameter + 0.25 * classes[1].diameter, WithinRel(2e-4, 1e-14));
  CHECK_THAT(classes[1].diameter / classes[0].diameter, WithinRel(2.0, 1e-14));
  CHECK(classes[0].weight == 0.75);
  // Uniform D (1 -+ W): <d> = D, <d^3> = (1 + W^2) D^3 (midpoints of equal-probability bins:
  // exact for the mean, 1 / M^2 for the cube).
  SizeDistribution uniform;
  uniform.kind = SizeKind::uniform;
  uniform.width = 0.3;
  double mean = 0, cube = 0;
  const auto u = size_classes(uniform, 256);
  for (const auto& c : u) mean += c.diameter / 256, cube += c.diameter * c.diameter * c.diameter / 256;
  CHECK_THAT(mean, WithinRel(2e-4, 1e-13));
  CHECK_THAT(cube, WithinRel(1.09 * 8e-12, 1e-5));
  // Lognormal (number mean D, width W) truncated at T standard deviations of ln d: the
  // truncated law's moments <d^k> = exp(k mu + k^2 s^2 / 2) [Phi(T - k s) - Phi(-T - k s)] /
  // [Phi(T) - Phi(-T)], with s^2 = ln(1 + W^2), mu = ln D - s^2 / 2.
  SizeDistribution lognormal;
  lognormal.kind = SizeKind::lognormal;
  lognormal.width = 0.3;
  lognormal.truncation = 2;
  const double s2 = std::log1p(0.09), sd = std::sqrt(s2), mu = std::log(2e-4) - s2 / 2;
  const auto phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  const auto moment = [&](double k) {
    return std::exp(k * mu + k * k * s2 / 2) * (phi(2 - k * sd) - phi(-2 - k * sd)) / (phi(2) - phi(-2));
  };
  double weights = 0;
  mean = cube = 0;
  for (const auto& c : size_classes(lognormal)) {
    weights += c.weight, mean += c.weight * c.diameter, cube += c.weight * std::pow(c.diameter, 3);
  }
  CHECK_THAT(mean / weights, WithinRel(moment(1), 1e-6));  // midpoints: O(1 / quantiles^2)
  CHECK_THAT(cube / weights, WithinRel(moment(3), 2e-6));
  // Listed radii: runs of equal count at their means.
  SizeDistribution listed;
  listed.kind = SizeKind::listed;
  listed.listed_radii = {1e-4, 1e-4, 2e-4, 2e-4};
  const auto runs = size_classes(listed, 2);
  REQUIRE(runs.size() == 2);
  CHECK(runs[0].diameter == 2e-4);
  CHECK(runs[1].diameter == 4e-4);
  CHECK(runs[1].weight == 2.0);
}

TEST_CASE("frictionless packings depend on the material and p0 only through E* / p0", "[dem][scene][pack]") {
  auto packed = [](double stiffening) {
    PreparationOptions options;
    options.particles = 60;
    options.pressure = 1e5 * stiffening;
    options.sizes.kind = SizeKind::uniform;
    options.sizes.width = 0.2;
    options.material.elastic = granmod::theory::Material(29e9 * stiffening, 0.2, 2e-4);
    options.seed = 4;
    return prepare_packing(options);
  };
  // 16 = 2^4: every scale, and the square root of each (time steps), is a power of 2, so each
  // enters as a product exact in floating point and the packings are the same to the bit.
  const PreparationResult glass = packed(1.0), stiff = packed(16.0);
  REQUIRE(glass.converged);
  CHECK(stiff.steps == glass.steps);
  CHECK(stiff.measurement.solid_fraction == glass.measurement.solid_fraction);
  CHECK(stiff.measurement.coordination.z_star == glass.measurement.coordination.z_star);
  const auto& a = glass.scene.particles;
  const auto& b = stiff.scene.particles;
  double largest = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) largest = std::max(largest, norm(a.position[i] - b.position[i]));
  CHECK(largest <= 1e-9 * 2e-4);
  const ElasticTensor soft = linear_response(glass.scene).elastic, hard = linear_response(stiff.scene).elastic;
  CHECK_THAT(hard.bulk / 16, WithinRel(soft.bulk, 1e-9));
  CHECK_THAT(hard.shear / 16, WithinRel(soft.shear, 1e-9));
}

TEST_CASE("material presets carry their constants and names", "[dem][scene]") {
  const auto steel = material_preset("steel");
  REQUIRE(steel);
  CHECK_THAT(steel->material.elastic.shear_modulus(), WithinRel(210e9 / 2.6, 1e-15));
  CHECK(steel->material.density == 7850);
  const auto quartz = material_preset("quartz");
  REQUIRE(quartz);
  // nu from K 36.6 and mu 45 GPa: the bulk modulus comes back as 2 mu (1 + nu) / (3 (1 - 2 nu)).
  const double nu = quartz->material.elastic.poisson_ratio();
  CHECK_THAT(2 * 45e9 * (1 + nu) / (3 * (1 - 2 * nu)), WithinRel(36.6e9, 1e-12));
  CHECK(preset_name_of(GrainMaterial{}) == "glass");
  CHECK(!material_preset("granite"));
  CHECK(material_preset_names() == "glass, steel, quartz");
}
