// The linear-response solvers (issue 19): the default (MINRES preconditioned by CHOLMOD's
// supernodal Cholesky of K0 + G) against LDL^T and closed forms, and the modes it reports on
// networks whose floppy and negative modes can be counted by hand.
#include <catch2/catch.hpp>
#include <cmath>

#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/prepare.hpp"
#include "scenes.hpp"

using namespace granmod::dem;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

using granmod::test::paper_radius;

namespace {

LinearResponseOptions with_solver(LinearSolver solver, bool rotations = true) {
  LinearResponseOptions options;
  options.solver = solver;
  options.rotations = rotations;
  return options;
}

}  // namespace

TEST_CASE("cholmod-minres equals LDL^T on a random frictional packing to 1e-9", "[dem][linear]") {
  PreparationOptions preparation;
  preparation.particles = 300;
  preparation.preparation_friction = 0.3;
  preparation.seed = 7;
  const PreparationResult packing = prepare_packing(preparation);
  REQUIRE(packing.converged);
  const LinearResponse exact = linear_response(packing.scene, with_solver(LinearSolver::ldlt));
  const LinearResponse fast = linear_response(packing.scene, with_solver(LinearSolver::cholmod_minres));
  CHECK(fast.residual <= 1e-10);
  CHECK(exact.residual <= 1e-10);
  REQUIRE(fast.iterations);
  CHECK(*fast.iterations < 100);  // the preconditioned spectrum lies in [-1, 1]
  CHECK(fast.factor_nonzeros);
  CHECK(fast.stages.factor >= 0);
  CHECK(fast.peak_memory_bytes > 0);
  double largest = 0;
  for (const auto& row : exact.elastic.stiffness)
    for (double v : row) largest = std::max(largest, std::abs(v));
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      CHECK_THAT(fast.elastic.stiffness[a][b], WithinAbs(exact.elastic.stiffness[a][b], 1e-9 * largest));
  CHECK_THAT(fast.elastic.bulk, WithinRel(exact.elastic.bulk, 1e-9));
  CHECK_THAT(fast.elastic.shear, WithinRel(exact.elastic.shear, 1e-9));
  // A packing in balance: whatever negative modes the prestress makes, the strains do not reach them.
  CHECK_FALSE(fast.unstable);
  CHECK(fast.warnings.empty());
}

TEST_CASE("cholmod-minres reproduces the FCC lattice's exact bulk modulus (SPEC 7)", "[dem][linear]") {
  const double spacing = 2 * paper_radius * (1 - 1e-3);
  const Scene lattice = granmod::test::fcc(3, paper_radius, spacing);
  const double overlap = 2 * paper_radius - spacing;
  const double kn = 29e9 * std::sqrt(2 * paper_radius * overlap) / 0.8;
  const double force = 2.0 / 3.0 * 29e9 * std::sqrt(2 * paper_radius) * std::pow(overlap, 1.5) / 0.8;
  const double n = 108, volume = n * std::pow(spacing, 3) / std::sqrt(2.0);
  const double pressure = 2 * std::sqrt(2.0) * force / (spacing * spacing);
  const double exact = 6 * n * kn * spacing * spacing / (9 * volume) + 2.0 / 3.0 * pressure;
  for (const bool rotations : {true, false}) {
    const LinearResponse r = linear_response(lattice, with_solver(LinearSolver::cholmod_minres, rotations));
    CHECK_THAT(r.elastic.bulk, WithinRel(exact, 1e-9));
    CHECK(r.floppy_modes == std::size_t{0});
    CHECK_FALSE(r.unstable);
  }
}

TEST_CASE("a straight frictional chain: its spins and gears are floppy, its bending modes negative", "[dem][linear]") {
  // Each sphere touches two neighbours on one axis. Spinning about that axis moves no contact
  // point, under springs and prestress alike: n floppy modes. Sideways, per direction, the
  // tangential springs leave n - 1 zero-energy modes (2n - 1 unknowns of displacement and
  // rotation, one sphere held, against n contact constraints). Where the centres move, the
  // compressive prestress makes such a mode negative (the chain buckles); with n even, one per
  // direction moves no centre (neighbours rolling on each other like gears) and stays floppy.
  for (const int n : {5, 6}) {
    const std::size_t gears = n % 2 == 0 ? 2 : 0;
    const Scene chain = granmod::test::chain(n, paper_radius, 2 * paper_radius * (1 - 1e-3), 10 * paper_radius);
    const LinearResponse ldlt = linear_response(chain, with_solver(LinearSolver::ldlt));
    CHECK(ldlt.rattlers == 0);
    CHECK(ldlt.contacts_used == std::size_t(n));
    CHECK(ldlt.floppy_modes.value() == std::size_t(n) + gears);
    CHECK(ldlt.negative_modes.value() == std::size_t(2 * (n - 1)) - gears);
    const LinearResponse fast = linear_response(chain, with_solver(LinearSolver::cholmod_minres));
    CHECK(fast.floppy_modes.value() == std::size_t(n) + gears);
    // The chain is uniform: every sphere is a centre of symmetry, no strain loads a bending mode.
    CHECK(fast.negative_modes_excited.value() == 0);
    CHECK_FALSE(fast.unstable);
    CHECK_THAT(fast.elastic.stiffness[0][0], WithinRel(ldlt.elastic.stiffness[0][0], 1e-9));
  }
}

TEST_CASE("a frictionless simple cubic lattice: its line slides are negative modes, excited once radii vary",
          "[dem][linear]") {
  // Without tangential springs every line of spheres along an axis slides along it at no spring
  // energy (3 L^2 lines, less the three through the held sphere), and the prestress of the
  // contacts to the neighbouring lines makes each slide negative.
  const int lattice = 4;
  const double spacing = 2 * paper_radius * (1 - 1e-3);
  const LinearResponse uniform_ldlt = linear_response(granmod::test::simple_cubic(lattice, paper_radius, spacing),
                                                      with_solver(LinearSolver::ldlt, false));
  CHECK(uniform_ldlt.floppy_modes.value() == 0);
  CHECK(uniform_ldlt.negative_modes.value() == std::size_t(3 * lattice * lattice - 3));
  // Equal spheres: by symmetry no strain loads a slide, and the state is the affine one.
  const LinearResponse uniform = linear_response(granmod::test::simple_cubic(lattice, paper_radius, spacing),
                                                 with_solver(LinearSolver::cholmod_minres, false));
  CHECK(uniform.negative_modes_excited.value() == 0);
  CHECK_FALSE(uniform.unstable);
  CHECK_THAT(uniform.elastic.bulk, WithinRel(uniform_ldlt.elastic.bulk, 1e-9));

  // Radii varied by up to 3e-4 (overlaps by up to 30 %): the contacts' prestress differs, a
  // shear strain pushes whole lines along themselves, and only the (negative) prestress resists.
  // Flagged, with a warning.
  const Scene varied = granmod::test::simple_cubic(lattice, paper_radius, spacing, 3e-4, 3);
  const LinearResponse unstable = linear_response(varied, with_solver(LinearSolver::cholmod_minres, false));
  CHECK(unstable.residual <= 1e-10);
  CHECK(unstable.negative_modes_excited.value() > 0);
  CHECK(unstable.negative_work_fraction.value() > 1e-4);
  CHECK(unstable.unstable);
  REQUIRE(unstable.warnings.size() == 1);
  CHECK_THAT(unstable.warnings[0], Catch::Contains("unstable"));
  // The solve is still exact: LDL^T gives the same (saddle-point) tensor.
  const LinearResponse varied_ldlt = linear_response(varied, with_solver(LinearSolver::ldlt, false));
  CHECK(varied_ldlt.negative_modes.value() == std::size_t(3 * lattice * lattice - 3));
  CHECK_THAT(unstable.elastic.shear, WithinRel(varied_ldlt.elastic.shear, 1e-8));
}

TEST_CASE("the tangential forces' turning: nothing without tangential forces, a small change with them",
          "[dem][linear]") {
  LinearResponseOptions turning = with_solver(LinearSolver::cholmod_minres);
  turning.tangential_turning = true;
  for (const double friction : {0.0, 0.3}) {
    PreparationOptions preparation;
    preparation.particles = 200;
    preparation.preparation_friction = friction;
    preparation.seed = 3;
    const PreparationResult packing = prepare_packing(preparation);
    REQUIRE(packing.converged);
    const LinearResponse plain = linear_response(packing.scene, with_solver(LinearSolver::cholmod_minres));
    const LinearResponse turned = linear_response(packing.scene, turning);
    CHECK(turned.residual <= 1e-10);  // of the true, non-symmetric K
    CHECK(turned.solver.find("GMRES") != std::string::npos);
    // Preconditioned by the LU of K itself (shifted by 1e-12 of its unit diagonal), GMRES needs
    // an iteration or two, where the Cholesky of K0 + G left it the mechanisms to find (24
    // iterations here, 2,000 at 10,000 spheres). An LU holds L and U: at least L's non-zeros.
    CHECK(turned.iterations.value() <= 3);
    CHECK(turned.lu_nonzeros.value() >= turned.factor_nonzeros.value());
    const double change = std::abs(turned.elastic.shear / plain.elastic.shear - 1);
    INFO("mu_prep " << friction << ": shear changes by " << change);
    if (friction == 0.0) {
      // A frictionless preparation leaves no tangential force to turn (T = 0 on every contact).
      CHECK(change < 1e-9);
    } else {
      // Terms of order |T| / (K_T l) against the springs' 1: a change, but a small one.
      CHECK(change > 1e-9);
      CHECK(change < 1e-3);
    }
  }
  // Only the MINRES path (GMRES in its place) takes a K that is not symmetric.
  turning.solver = LinearSolver::ldlt;
  PreparationOptions preparation;
  preparation.particles = 60;
  preparation.preparation_friction = 0.3;
  CHECK_THROWS_AS(linear_response(prepare_packing(preparation).scene, turning), InvalidArgument);
}

TEST_CASE("the automatic solver: conjugate gradients on a dense network, the factor near isostaticity",
          "[dem][linear]") {
  PreparationOptions preparation;
  preparation.particles = 300;
  preparation.preparation_friction = 0.0;  // frictionless: Z* ~ 6.1, two above the no-slip law's 4
  preparation.seed = 3;
  const PreparationResult dense = prepare_packing(preparation);
  REQUIRE(dense.converged);
  const LinearResponse exact = linear_response(dense.scene, with_solver(LinearSolver::ldlt));
  const LinearResponse automatic = linear_response(dense.scene);
  CHECK_THAT(automatic.solver, Catch::Matchers::StartsWith("automatic: conjugate gradients"));
  CHECK(automatic.residual <= LinearResponseOptions{}.automatic_cg_tolerance);
  CHECK_FALSE(automatic.factor_nonzeros);
  // Stopped at a loose residual, the moduli still hold to its square (the variational form):
  // the tensor is as symmetric as the exact one is, which a form linear in q's error is not
  // (C_ab against C_ba there differs by about the residual).
  double largest = 0, asymmetry = 0;
  for (std::size_t a = 0; a < 6; ++a)
    for (std::size_t b = 0; b < 6; ++b) {
      largest = std::max(largest, std::abs(automatic.elastic.stiffness[a][b]));
      asymmetry = std::max(asymmetry, std::abs(automatic.elastic.stiffness[a][b] - automatic.elastic.stiffness[b][a]));
    }
  CHECK(asymmetry <= 1e-8 * largest);
  CHECK_THAT(automatic.elastic.bulk, WithinRel(exact.elastic.bulk, 1e-8));
  CHECK_THAT(automatic.elastic.shear, WithinRel(exact.elastic.shear, 1e-8));
  CHECK_THAT(automatic.elastic.shear_12, WithinRel(exact.elastic.shear_12, 1e-8));
  // Read frictionless (translations only, isostatic at 6) the same network is near isostatic.
  const LinearResponse translations = linear_response(dense.scene, with_solver(LinearSolver::automatic, false));
  CHECK_THAT(translations.solver, Catch::Matchers::Contains("Z* is within 1 of the isostatic Z"));
  CHECK(translations.factor_nonzeros);
}
