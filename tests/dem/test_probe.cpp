// Strain probes (SPEC 5, 7): the FCC lattice's exact bulk modulus, reversibility of a tiny
// increment, and a random packing's moduli bounded by the affine ones.
#include <catch2/catch.hpp>
#include <cmath>

#include "granmod/base/errors.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/dem/probe.hpp"
#include "scenes.hpp"

using namespace granmod::dem;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

using granmod::test::paper_radius;

TEST_CASE("FCC lattice: the probe's bulk modulus is sum K_N l^2 / (9 V) + (2/3) p", "[dem][probe]") {
  const double spacing = 2 * paper_radius * (1 - 1e-3);
  Scene lattice = granmod::test::fcc(3, paper_radius, spacing);
  ProbeOptions options;
  options.strain = 1e-6;
  options.central_difference = true;
  const ProbeResult result = run_probe(lattice, options);
  // SPEC 7 by hand: 6 contacts per sphere, K_N = mu d^1/2 delta^1/2 / (1 - nu), V = N l^3 / sqrt 2.
  const double overlap = 2 * paper_radius - spacing;
  const double kn = 29e9 * std::sqrt(2 * paper_radius * overlap) / 0.8;
  const double p_contact = 2.0 / 3.0 * 29e9 * std::sqrt(2 * paper_radius) * std::pow(overlap, 1.5) / 0.8;
  const double n = 108, volume = n * std::pow(spacing, 3) / std::sqrt(2.0);
  const double pressure = 2 * std::sqrt(2.0) * p_contact / (spacing * spacing);
  const double exact = 6 * n * kn * spacing * spacing / (9 * volume) + 2.0 / 3.0 * pressure;
  REQUIRE(result.central_modulus);
  // Central difference: the Hertz curvature enters at (e / (delta/l))^2 ~ 1e-6.
  CHECK_THAT(*result.central_modulus, WithinRel(exact, 1e-5));
  // Forward (secant) modulus: off by the curvature, about e / (2 delta/l) ~ 2.5e-4 here.
  CHECK_THAT(result.modulus, WithinRel(exact, 1e-3));
  CHECK(result.forward.converged);
  CHECK(result.irreversibility.zeta.mean_ratio < 1e-6);
  CHECK(result.irreversibility.chi.mean_ratio < 1e-6);
  CHECK(result.irreversibility.lost == 0);
  CHECK(result.irreversibility.gained == 0);
  // Linear response: no curvature at all, and no fluctuations by symmetry; the factor counts
  // no floppy mode, and the automatic choice (conjugate gradients, Z = 12) gives the same.
  LinearResponseOptions factor;
  factor.solver = LinearSolver::cholmod_minres;
  const LinearResponse linear = linear_response(lattice, factor);
  CHECK_THAT(linear.elastic.bulk, WithinRel(exact, 1e-9));
  CHECK(linear.floppy_modes == std::size_t{0});
  const LinearResponse automatic = linear_response(lattice);
  CHECK_THAT(automatic.elastic.bulk, WithinRel(exact, 1e-9));
  CHECK_THAT(automatic.solver, Catch::Matchers::StartsWith("automatic: conjugate gradients"));
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      CHECK_THAT(linear.elastic.stiffness[a][b],
                 WithinAbs(linear.elastic.stiffness[b][a], 1e-12 * linear.elastic.bulk));
}

TEST_CASE("frictionless probe of an FCC crystal: the central-force moduli with their prestress terms", "[dem][probe]") {
  const double spacing = 2 * paper_radius * (1 - 1e-3);
  const Scene lattice = granmod::test::fcc(3, paper_radius, spacing);
  const double overlap = 2 * paper_radius - spacing;
  const double kn = 29e9 * std::sqrt(2 * paper_radius * overlap) / 0.8;
  const double p_contact = 2.0 / 3.0 * 29e9 * std::sqrt(2 * paper_radius) * std::pow(overlap, 1.5) / 0.8;
  const double pressure = 2 * std::sqrt(2.0) * p_contact / (spacing * spacing);
  // sigma = (1/V) sum P l n n; under eps_12 = eps_21 = -g/2: dsigma_12/dg = (1/V) sum [K_N l^2 n1^2 n2^2
  // - (P l / 2)(n1^2 + n2^2 - 2 n1^2 n2^2)]; per sphere the six bonds give 1/2 and 3, and
  // N/V = sqrt 2 / l^3, p = 2 N P l / V: C66 = K_N / (sqrt 2 l) - (3/4) p.
  const double c66 = kn / (std::sqrt(2.0) * spacing) - 0.75 * pressure;
  const double bulk = 2 * std::sqrt(2.0) / 3 * kn / spacing + 2.0 / 3.0 * pressure;  // sum K_N l^2 / 9V + 2p/3
  ProbeOptions options;
  options.law = ProbeLaw::frictionless;
  options.mode = ProbeMode::shear;
  options.strain = 1e-6;
  options.central_difference = true;
  const ProbeResult shear = run_probe(lattice, options);
  CHECK(shear.friction_model.find("frictionless") == 0);
  REQUIRE(shear.central_modulus);
  CHECK_THAT(*shear.central_modulus, WithinRel(c66, 1e-5));
  options.mode = ProbeMode::volume;
  CHECK_THAT(*run_probe(lattice, options).central_modulus, WithinRel(bulk, 1e-5));
  // The linear response on translations only: the same to round-off, and 3N - 3 degrees of freedom.
  LinearResponseOptions linear;
  linear.rotations = false;
  const LinearResponse response = linear_response(lattice, linear);
  CHECK_THAT(response.elastic.shear_12, WithinRel(c66, 1e-9));
  CHECK_THAT(response.elastic.bulk, WithinRel(bulk, 1e-9));
  CHECK(response.degrees_of_freedom == 3 * 108 - 3);
}

TEST_CASE("a given increment is the one applied: the mode's own gives the mode's probe to the bit", "[dem][probe]") {
  // (LAMMPS's simple shear against it: tests/interop/test_lammps_probe.sh.)
  Scene lattice = granmod::test::fcc(3, paper_radius, 2 * paper_radius * (1 - 1e-3));
  ProbeOptions options;
  options.mode = ProbeMode::shear;
  options.strain = 1e-6;
  const ProbeResult symmetric = run_probe(lattice, options);
  Mat3 gradient;  // eps_12 = eps_21 = -g/2 (compression positive g)
  gradient.m[0][1] = gradient.m[1][0] = -0.5e-6;
  options.gradient = gradient;
  CHECK(run_probe(lattice, options).modulus == symmetric.modulus);
  gradient.m[1][0] = 0;  // x -> x - g y: the same strain and a rotation by g/2
  options.gradient = gradient;
  CHECK(run_probe(lattice, options).modulus != symmetric.modulus);
  options.strain.reset();
  CHECK_THROWS_WITH(run_probe(lattice, options), Catch::Contains("needs its strain"));
}

TEST_CASE("random packing: volume and shear probes, reversible volume increments", "[dem][probe]") {
  PreparationOptions preparation;
  preparation.particles = 500;
  preparation.preparation_friction = 0.3;
  preparation.seed = 3;
  const PreparationResult packing = prepare_packing(preparation);
  REQUIRE(packing.converged);
  ProbeOptions volume;
  const ProbeResult bulk = run_probe(packing.scene, volume);
  // Default strain: a stress change of about 1 % of p (at most, since the affine modulus used
  // to size it bounds the true one from above).
  const double change = bulk.modulus * bulk.strain / packing.measurement.pressure;
  CHECK(change > 0.001);
  CHECK(change < 0.012);
  CHECK(bulk.forward.converged);
  CHECK(bulk.backward.converged);
  CHECK(bulk.irreversibility.zeta.mean_ratio < 0.5);
  ProbeOptions shear;
  shear.mode = ProbeMode::shear;
  const ProbeResult g = run_probe(packing.scene, shear);
  CHECK(g.modulus > 0);
  CHECK(g.modulus < 2 * bulk.modulus);
  CHECK(g.irreversibility.reference == bulk.irreversibility.reference);

  // Linear response against the nonlinear probe at small strain (central differences, so the
  // Hertz curvature is gone): bulk within 2 % as the issue asks, and the shear component too.
  ProbeOptions small_volume;
  small_volume.strain = 1e-7;
  small_volume.central_difference = true;
  small_volume.unbalanced_tolerance = 1e-6;
  ProbeOptions small_shear = small_volume;
  small_shear.mode = ProbeMode::shear;
  const ProbeResult bulk_small = run_probe(packing.scene, small_volume);
  const ProbeResult shear_small = run_probe(packing.scene, small_shear);
  // Contacts that touch at zero gap may close; they carry next to no force, so the comparison
  // still holds (the condition is that no load-bearing contact changes).
  INFO("contacts gained " << bulk_small.irreversibility.gained << ", lost " << bulk_small.irreversibility.lost);
  INFO("bulk: linear " << linear_response(packing.scene).elastic.bulk << ", probe " << *bulk_small.central_modulus);
  const LinearResponse linear = linear_response(packing.scene);
  CHECK_THAT(linear.elastic.bulk, WithinRel(*bulk_small.central_modulus, 0.02));
  CHECK_THAT(linear.elastic.shear_12, WithinRel(*shear_small.central_modulus, 0.02));
  // The affine bulk modulus of the same network (SPEC 7: sum K_N l^2 / (9V) + (2/3) p) bounds
  // the relaxed ones from above.
  const Engine<HertzMindlinNoSlip> engine(packing.scene, {});
  const double affine = affine_bulk_modulus(engine) + 2.0 / 3.0 * packing.measurement.pressure;
  CHECK(linear.elastic.bulk < affine);
  CHECK(bulk_small.modulus < affine);

  // The thread count changes nothing: the engine's sums have a fixed order.
  ProbeOptions two_threads = volume;
  two_threads.threads = 2;
  const ProbeResult parallel = run_probe(packing.scene, two_threads);
  CHECK(parallel.modulus == bulk.modulus);
  CHECK(parallel.irreversibility.zeta.mean_ratio == bulk.irreversibility.zeta.mean_ratio);
}

TEST_CASE("bad probe strains are refused", "[dem][probe]") {
  Scene lattice = granmod::test::fcc(3, paper_radius, 2 * paper_radius * (1 - 1e-3));
  ProbeOptions options;
  options.strain = 0.0;
  CHECK_THROWS_AS(run_probe(lattice, options), granmod::InvalidArgument);
  options.strain = 0.5;
  CHECK_THROWS_AS(run_probe(lattice, options), granmod::InvalidArgument);
  Scene apart = granmod::test::fcc(3, paper_radius, 2.1 * paper_radius);
  CHECK_THROWS_AS(run_probe(apart, {}), granmod::InvalidArgument);
}
