// The rungs below the nonlinear probe (issue 5): each agrees with what symmetry or algebra
// says it must, independently of the others.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "granmod/base/errors.hpp"
#include "granmod/dem/ladder.hpp"
#include "granmod/dem/prepare.hpp"
#include "scenes.hpp"

using namespace granmod::dem;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

using granmod::test::paper_radius;

namespace {

// One small frictional packing for the test cases of this file (preparing it is the slow part).
const PreparationResult& small_packing() {
  static const PreparationResult packing = [] {
    PreparationOptions preparation;
    preparation.particles = 300;
    preparation.preparation_friction = 0.3;
    preparation.seed = 5;
    return prepare_packing(preparation);
  }();
  return packing;
}

// SPEC 7: the FCC lattice's exact bulk modulus, sum K_N l^2 / (9 V) + (2/3) p.
double fcc_bulk(double spacing, int cells) {
  const double overlap = 2 * paper_radius - spacing;
  const double kn = 29e9 * std::sqrt(2 * paper_radius * overlap) / 0.8;
  const double force = 2.0 / 3.0 * 29e9 * std::sqrt(2 * paper_radius) * std::pow(overlap, 1.5) / 0.8;
  const double n = 4.0 * cells * cells * cells, volume = n * std::pow(spacing, 3) / std::sqrt(2.0);
  const double pressure = 2 * std::sqrt(2.0) * force / (spacing * spacing);
  return 6 * n * kn * spacing * spacing / (9 * volume) + 2.0 / 3.0 * pressure;
}

}  // namespace

TEST_CASE("FCC lattice: every network rung and the tensor probe equal the affine answer", "[dem][ladder]") {
  const double spacing = 2 * paper_radius * (1 - 1e-3);
  const Scene lattice = granmod::test::fcc(3, paper_radius, spacing);
  const double exact = fcc_bulk(spacing, 3);
  // Every sphere is a centre of symmetry: the affine field is in equilibrium, so no relaxation
  // (local or global) changes anything.
  const ElasticTensor affine = network_approximation(lattice, NetworkApproximation::affine);
  const ElasticTensor particle = network_approximation(lattice, NetworkApproximation::local_particle);
  const ElasticTensor pair = network_approximation(lattice, NetworkApproximation::local_pair);
  LinearResponseOptions cg;
  cg.solver = LinearSolver::conjugate_gradient;
  const LinearResponse iterative = linear_response(lattice, cg);
  CHECK_THAT(affine.bulk, WithinRel(exact, 1e-9));
  for (const ElasticTensor* t : {&particle, &pair, &iterative.elastic}) {
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b) CHECK_THAT(t->stiffness[a][b], WithinAbs(affine.stiffness[a][b], 1e-9 * exact));
  }
  // Cubic symmetry: C11 = C22 = C33, C44 = C55 = C66, no coupling of normal and shear parts.
  CHECK_THAT(affine.stiffness[1][1], WithinRel(affine.stiffness[0][0], 1e-12));
  CHECK_THAT(affine.stiffness[5][5], WithinRel(affine.stiffness[3][3], 1e-12));
  CHECK_THAT(affine.stiffness[0][3], WithinAbs(0.0, 1e-12 * exact));

  ProbeOptions probe;
  probe.strain = 1e-6;
  probe.central_difference = true;
  const TensorProbeResult tensor = run_tensor_probe(lattice, probe);
  REQUIRE(tensor.converged);
  CHECK_THAT(tensor.elastic.bulk, WithinRel(exact, 1e-5));
  CHECK_THAT(tensor.elastic.shear_12, WithinRel(affine.shear_12, 1e-5));
  CHECK_THAT(tensor.elastic.shear, WithinRel(affine.shear, 1e-5));
}

TEST_CASE("FCC lattice: the strain scan, exact from 1e-9 to 1e-5, refused below the round-off floor", "[dem][probe]") {
  const double spacing = 2 * paper_radius * (1 - 1e-3);
  const Scene lattice = granmod::test::fcc(3, paper_radius, spacing);
  const double exact = fcc_bulk(spacing, 3);
  const double shear_12 = network_approximation(lattice, NetworkApproximation::affine).shear_12;
  ProbeOptions probe;
  probe.central_difference = true;
  for (double strain : {1e-9, 1e-8, 1e-7, 1e-6, 1e-5}) {
    INFO("strain " << strain);
    probe.strain = strain;
    probe.mode = ProbeMode::volume;
    CHECK_THAT(*run_probe(lattice, probe).central_modulus, WithinRel(exact, 1e-6));
    probe.mode = ProbeMode::shear;
    CHECK_THAT(*run_probe(lattice, probe).central_modulus, WithinRel(shear_12, 1e-6));
  }
  // The floor (SPEC 1 and the probe's rule): positions carry eps x the cell edge of round-off,
  // overlaps the same, Hertz forces 1.5 P / delta times it; a strain is refused when its affine
  // stress change is within a thousand times that of p. Here the change is K e in each normal
  // component, so the floor is e = 1000 x 1.5 eps L / delta x p / K.
  const double overlap = 2 * paper_radius - spacing;
  const double edge = 3 * spacing * std::sqrt(2.0);
  const double force = 2.0 / 3.0 * 29e9 * std::sqrt(2 * paper_radius) * std::pow(overlap, 1.5) / 0.8;
  const double pressure = 2 * std::sqrt(2.0) * force / (spacing * spacing);
  const double floor = 1000 * 1.5 * std::numeric_limits<double>::epsilon() * edge / overlap * pressure / exact;
  probe.mode = ProbeMode::volume;
  probe.strain = 2 * floor;
  CHECK_THAT(*run_probe(lattice, probe).central_modulus, WithinRel(exact, 1e-3));
  probe.strain = 0.5 * floor;
  CHECK_THROWS_AS(run_probe(lattice, probe), StrainOutOfRange);
}

TEST_CASE("FCC lattice: the whole ladder runs; its equal forces leave only the fitted rung without moduli",
          "[dem][ladder]") {
  const double spacing = 2 * paper_radius * (1 - 1e-3);
  LadderOptions options;
  options.probe.strain = 1e-6;
  options.probe.central_difference = true;
  const Ladder ladder = run_ladder(granmod::test::fcc(3, paper_radius, spacing), options);
  REQUIRE(ladder.rungs.size() == 7);
  for (const auto& rung : ladder.rungs) {
    INFO(to_string(rung.model));
    if (rung.model == LadderModel::theory_fitted) {
      CHECK_THAT(rung.failure, Catch::Contains("no force law fits"));
      CHECK(std::isnan(rung.bulk));
    } else {
      CHECK(rung.failure.empty());
      CHECK(std::isfinite(rung.bulk));
    }
  }
  CHECK_THAT(ladder.rungs[5].bulk, WithinRel(fcc_bulk(spacing, 3), 1e-9));  // linear_response
  // Every force equal: the sample's own stiffness factor <f^(1/3)> is 1.
  CHECK_THAT(ladder.theory.sample_stiffness_factor, WithinRel(1.0, 1e-12));
}

TEST_CASE("random packing: conjugate gradients equal LDL^T and the affine rung bounds the relaxed ones",
          "[dem][ladder]") {
  const PreparationResult& packing = small_packing();
  REQUIRE(packing.converged);
  LinearResponseOptions direct, iterative;
  direct.solver = LinearSolver::ldlt;
  iterative.solver = LinearSolver::conjugate_gradient;
  const LinearResponse a = linear_response(packing.scene, direct);
  const LinearResponse b = linear_response(packing.scene, iterative);
  REQUIRE(a.floppy_modes);
  REQUIRE(b.iterations);
  CHECK_FALSE(b.floppy_modes);
  // Eigen's CG stops on its recursively updated residual; the true one is within rounding of it.
  CHECK(b.residual <= 2 * iterative.cg_tolerance);
  // The modulus is a quadratic form in the solution: a relative residual r leaves ~r^2 of it.
  CHECK_THAT(b.elastic.bulk, WithinRel(a.elastic.bulk, 1e-6));
  CHECK_THAT(b.elastic.shear, WithinRel(a.elastic.shear, 1e-6));

  const ElasticTensor affine = network_approximation(packing.scene, NetworkApproximation::affine);
  const ElasticTensor particle = network_approximation(packing.scene, NetworkApproximation::local_particle);
  // Each relaxation lowers the energy of every strain: C - C_affine is negative semi-definite,
  // so the isotropic averages (positive combinations of energies) fall.
  CHECK(a.elastic.bulk < affine.bulk);
  CHECK(a.elastic.shear < affine.shear);
  CHECK(particle.bulk < affine.bulk);
  CHECK(particle.shear < affine.shear);
  // The affine network bulk modulus without its O(p) terms is sum K_N l^2 / (9 V) (SPEC 7).
  const Engine<HertzMindlinNoSlip> engine(packing.scene, {});
  const Measurement m = measure(engine);
  CHECK_THAT(affine.bulk, WithinRel(affine_bulk_modulus(engine) + 2.0 / 3.0 * m.pressure, 0.01));
}

TEST_CASE("random packing: the ladder's order, its reference and its closed-form rung", "[dem][ladder]") {
  const PreparationResult& packing = small_packing();
  REQUIRE(packing.converged);
  const Ladder ladder = run_ladder(packing.scene, {});
  const char* names[] = {"theory_exponential", "theory_fitted",   "affine",   "local_particle",
                         "local_pair",         "linear_response", "nonlinear"};
  REQUIRE(ladder.rungs.size() == 7);
  for (std::size_t k = 0; k < 7; ++k) {
    CHECK(std::string(to_string(ladder.rungs[k].model)) == names[k]);
    CHECK(ladder.rungs[k].seconds >= 0);
    CHECK(ladder.rungs[k].bulk > 0);
    CHECK(ladder.rungs[k].shear > 0);
  }
  CHECK(ladder.rungs.back().bulk_error == 0.0);
  // Linear response and nonlinear probe (1 % stress change, secant) agree to a few per cent.
  CHECK(std::abs(ladder.rungs[5].bulk_error) < 0.03);
  CHECK(std::abs(ladder.rungs[5].shear_error) < 0.05);

  // The first rung by hand (SPEC 3, 4): Z*, phi (1 - x0), p; K_N with Gamma(4/3); the corrected
  // bulk bracket.
  const auto& m = ladder.theory.measurement;
  const double z = m.coordination.z_star, phi = m.solid_fraction * (1 - m.coordination.rattler_fraction);
  const double mu = 29e9, nu = 0.2, d = 2 * paper_radius, pi = std::acos(-1.0);
  const double kn =
      d * std::tgamma(4.0 / 3.0) * std::cbrt(3 * pi * mu * mu * m.pressure / (2 * (1 - nu) * (1 - nu) * z * phi));
  const double bracket = 2.8 * z + 14.5 / std::pow(z, 3) - 38 / (z * z) + 33.6 / z - 12.7;
  CHECK_THAT(ladder.rungs[0].bulk, WithinRel(phi * kn / (5 * pi * d) * bracket, 1e-10));
}

TEST_CASE("random packing: a linear response that refuses leaves the other rungs standing", "[dem][ladder]") {
  const PreparationResult& packing = small_packing();
  REQUIRE(packing.converged);
  LadderOptions options;
  options.linear.solver = LinearSolver::conjugate_gradient;
  options.linear.cg_max_iterations = 1;  // far too few: CG must refuse
  const Ladder ladder = run_ladder(packing.scene, options);
  REQUIRE(ladder.rungs.size() == 7);
  CHECK(ladder.rungs[5].model == LadderModel::linear_response);
  CHECK_THAT(ladder.rungs[5].failure, Catch::Contains("conjugate gradients"));
  CHECK(std::isnan(ladder.rungs[5].bulk));
  for (std::size_t k : {0, 1, 2, 3, 4, 6}) {
    CHECK(ladder.rungs[k].failure.empty());
    CHECK(std::isfinite(ladder.rungs[k].bulk));
  }
}

TEST_CASE("random packing: a refit holding the paper's coefficients is the theory_exponential rung again",
          "[dem][ladder]") {
  const PreparationResult& packing = small_packing();
  REQUIRE(packing.converged);
  LadderOptions options;
  const double ratio = 2 * (1 - 0.2) / (2 - 0.2);  // K_T/K_N, Hertz-Mindlin at nu = 0.2
  options.refit = granmod::theory::paper_coefficients(ratio, {4.0, 22.0 / 3.0, 1e3, 1e7, 0.0, 1.0});
  const Ladder ladder = run_ladder(packing.scene, options);
  REQUIRE(ladder.rungs.size() == 8);
  REQUIRE(ladder.rungs[2].model == LadderModel::theory_refit);
  CHECK_THAT(ladder.rungs[2].bulk, WithinRel(ladder.rungs[0].bulk, 1e-12));
  CHECK_THAT(ladder.rungs[2].shear, WithinRel(ladder.rungs[0].shear, 1e-12));
  CHECK(ladder.theory.warnings.empty());
  // Outside its data it still gives moduli, with a warning that says why.
  options.refit->range.pressure_max = 1e4;
  const Ladder outside = run_ladder(packing.scene, options);
  REQUIRE(outside.theory.warnings.size() == 1);
  CHECK_THAT(outside.theory.warnings[0], Catch::Contains("theory_refit: p0"));
}
