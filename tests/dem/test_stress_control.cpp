// Stress control (fire.hpp's CellControl) and the affine strain that keeps the neighbour list
// (PairList::strain_affinely): a strain that closes a gap wider than the skin still brings the
// contact in; a sheared FCC lattice relaxed under p0 returns to a cube at the analytic overlap;
// a frictionless packing near jamming (100 Pa) reaches every tolerance.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "granmod/dem/enthalpy_minimiser.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/dem/relax.hpp"
#include "scenes.hpp"

using namespace granmod::dem;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

using granmod::test::paper_radius;

namespace {
// Glass (SPEC 1): E* of two identical spheres E / (2 (1 - nu^2)), E = 2 mu (1 + nu).
constexpr double effective_modulus = 2 * 29e9 * 1.2 / (2 * (1 - 0.04));
double hertz_force(double overlap) {
  return 4.0 / 3.0 * effective_modulus * std::sqrt(paper_radius / 2 * overlap) * overlap;
}

// 100 spheres near jamming, at 100 Pa, with the default tolerances.
PreparationResult near_jamming(double friction, std::uint64_t seed, int servo_iterations = 200) {
  PreparationOptions options;
  options.particles = 100;
  options.pressure = 100;
  options.preparation_friction = friction;
  options.seed = seed;
  options.max_servo_iterations = servo_iterations;
  return prepare_packing(options);
}

void check_every_tolerance(const PreparationResult& result, double p0 = 100) {
  const Measurement& m = result.measurement;
  CHECK(result.converged);
  CHECK(std::abs(m.pressure - p0) / p0 <= 1e-3);
  CHECK(m.deviatoric_over_p <= 1e-3);
  CHECK(m.unbalanced_force_ratio <= 1e-4);
  CHECK(m.unbalanced_torque_ratio <= 1e-4);
}
// The FCC lattice's cell sheared, far from q/p = 0.
void shear_fcc(Engine<FrictionlessHertz>& engine) {
  Mat3 shear = Mat3::diagonal(2e-4, -1e-4, 0.0);
  shear.m[0][1] = shear.m[1][0] = 3e-4;
  shear.m[1][2] = shear.m[2][1] = -2e-4;
  engine.deform(shear);
  REQUIRE(deviatoric_ratio(contact_stress(engine)) > 0.05);
}

// Relaxed under `target`: its stress, and the 3 x 3 x 3 FCC cube of nearest-neighbour distance
// l = 2R - overlap up to a rotation (the metric H^T H of the lattice is (3 a)^2 I, a = sqrt(2) l),
// every contact at `overlap`.
void check_fcc_cube(const Engine<FrictionlessHertz>& engine, double target, double overlap) {
  const Mat3 stress = contact_stress(engine);
  CHECK_THAT(stress.trace() / 3, WithinRel(target, 2e-7));
  CHECK(deviatoric_ratio(stress) <= 2e-7);
  const double spacing = 2 * paper_radius - overlap;
  const Mat3& h = engine.scene().cell.lattice();
  const double side_squared = 18 * spacing * spacing;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double metric = 0.0;
      for (int k = 0; k < 3; ++k) metric += h.m[k][a] * h.m[k][b];
      CHECK_THAT(metric / side_squared, WithinAbs(a == b ? 1.0 : 0.0, 1e-6));
    }
  for (const auto& c : contacts(engine)) CHECK_THAT(c.overlap, WithinRel(overlap, 1e-4));
}
}  // namespace

TEST_CASE("an affine strain kept from the neighbour list still brings in the contacts it closes", "[dem][stress]") {
  // Two spheres 0.15 R apart, wider than the skin (0.05 d = 0.1 R), so not listed: compressed
  // along x in steps of 1e-3 until they overlap by 0.01 R. No particle moves against the affine
  // field, so only the strain since the build can tell the list to grow. Once inside the cell,
  // once across its boundary (the pair's periodic image shift moves with the cell).
  const double edge = 20 * paper_radius, gap = 0.15 * paper_radius;
  const double start = 2 * paper_radius + gap, end = 1.99 * paper_radius;
  for (const bool across : {false, true}) {
    Scene scene = granmod::test::two_spheres(paper_radius, gap, edge);
    if (across) {
      scene.particles.position[0].x = 0.5 * paper_radius;
      scene.particles.position[1].x = edge + 0.5 * paper_radius - start;
    }
    Engine<FrictionlessHertz> engine(scene, {});
    REQUIRE(contact_count(engine) == 0);
    const int increments = 75;
    const double step = std::pow(end / start, 1.0 / increments) - 1;
    for (int k = 0; k < increments; ++k) {
      engine.strain_affinely(Mat3::diagonal(step, 0, 0));
      engine.compute_forces(0.0);
    }
    INFO((across ? "across the boundary" : "inside the cell"));
    REQUIRE(contact_count(engine) == 1);
    const auto contact = contacts(engine).front();
    CHECK_THAT(contact.overlap, WithinRel(2 * paper_radius - end, 1e-9));
    CHECK_THAT(contact.normal_force, WithinRel(hertz_force(2 * paper_radius - end), 1e-8));
    CHECK(engine.neighbour_builds() > 1);
  }
}

TEST_CASE("a sheared FCC lattice relaxed under p0 returns to a cube at the analytic overlap", "[dem][stress]") {
  // Target: the FCC pressure 2 sqrt(2) P(delta) / l^2 (l = 2R - delta) at delta = 1e-3 R. The
  // lattice starts at another overlap with a shear: every sphere is a centre of symmetry, so
  // only the cell moves, and the enthalpy minimum is the cube of nearest-neighbour distance l.
  const double overlap = 1e-3 * paper_radius, spacing = 2 * paper_radius - overlap;
  const double target = 2 * std::sqrt(2.0) * hertz_force(overlap) / (spacing * spacing);
  Engine<FrictionlessHertz> engine(granmod::test::fcc(3, paper_radius, 2 * paper_radius - 2e-3 * paper_radius), {});
  shear_fcc(engine);
  RelaxOptions options;
  options.tolerances.unbalanced = 1e-6;
  options.target_pressure = target;
  options.tolerances.pressure = 1e-7;
  options.tolerances.deviatoric = 1e-7;
  options.max_steps = 200000;
  const FireResult result = relax_to_balance(engine, options);
  REQUIRE(result.converged);
  check_fcc_cube(engine, target, overlap);
}

TEST_CASE("a frictionless packing near jamming (100 Pa) reaches every tolerance", "[dem][stress][pack]") {
  const PreparationResult result = near_jamming(0.0, 2);
  check_every_tolerance(result);
  // Maxwell's count for the N' spheres of the backbone in a periodic cell: 3 (N' - 1) degrees
  // of freedom need Z* >= 6 (1 - 1/N'); 100 Pa is close enough to jamming that few are extra.
  const auto& coordination = result.measurement.coordination;
  const double backbone = (1 - coordination.rattler_fraction) * 100;
  CHECK(coordination.z_star >= 6 * (1 - 1 / backbone) - 1e-12);
  CHECK(coordination.z_star < 6.2);
}

TEST_CASE("with friction, what the servo leaves unconverged the stress-controlled relaxation finishes",
          "[dem][stress][pack]") {
  // mu_prep = 1 near jamming: the fixed-cell servo does not converge in 20 steps here (nor in
  // 200, measured), and the relaxation under p0 that follows does.
  const PreparationResult result = near_jamming(1.0, 3, 20);
  CHECK(result.outer_iterations > 20);  // the fallback ran
  check_every_tolerance(result);
}

TEST_CASE("a packing compressed further from a lower pressure reaches every tolerance at the new p0",
          "[dem][stress][pack]") {
  const double friction = GENERATE(0.0, 0.3);
  PreparationOptions options;
  options.particles = 100;
  options.pressure = 100;
  options.preparation_friction = friction;
  options.seed = 4;
  const PreparationResult low = prepare_packing(options);
  REQUIRE(low.converged);
  options.pressure = 1e4;
  options.start = low.scene;
  const PreparationResult high = prepare_packing(options);
  INFO("mu_prep " << friction);
  check_every_tolerance(high, 1e4);
  const Measurement& m = high.measurement;
  // The same grains (the engine keeps them in its own spatial order), loaded: compressed, not
  // remade.
  auto ids = [](std::vector<std::uint64_t> id) {
    std::sort(id.begin(), id.end());
    return id;
  };
  CHECK(ids(high.scene.particles.id) == ids(low.scene.particles.id));
  CHECK(m.solid_fraction > low.measurement.solid_fraction);
  CHECK(high.scene.contact.friction == friction);

  // Refused: another particle count, and checkpoints (they would not know the start).
  options.particles = 99;
  CHECK_THROWS_WITH(prepare_packing(options), Catch::Contains("has 100 particles, not 99"));
  options.particles = 100;
  PreparationCheckpoints every;
  every.every_steps = 1;
  every.save = [](const std::string&) {};
  CHECK_THROWS_WITH(prepare_packing(options, {}, every), Catch::Contains("takes no checkpoints"));
}

TEST_CASE("the enthalpy minimiser brings a sheared, jittered FCC lattice to the cube of the analytic overlap",
          "[dem][stress][minimiser]") {
  // The same target as FIRE's above, from a lattice sheared and with every sphere moved off its
  // site: the enthalpy minimum is the FCC cube of nearest-neighbour distance l, up to a
  // translation and a rotation.
  const double overlap = 1e-3 * paper_radius, spacing = 2 * paper_radius - overlap;
  const double target = 2 * std::sqrt(2.0) * hertz_force(overlap) / (spacing * spacing);
  Engine<FrictionlessHertz> engine(
      granmod::test::jittered_fcc(3, paper_radius, 2 * paper_radius - 2e-3 * paper_radius, 3e-4 * paper_radius, 7), {});
  shear_fcc(engine);
  EnthalpyMinimiserOptions options;
  options.pressure = target;
  options.tolerances.unbalanced = 1e-6;
  options.tolerances.pressure = 1e-7;
  options.tolerances.deviatoric = 1e-7;
  options.max_displacement = overlap;
  const EnthalpyMinimiserResult result = minimise_enthalpy(engine, options);
  REQUIRE(result.converged);
  check_fcc_cube(engine, target, overlap);
  REQUIRE(contact_count(engine) == 6 * engine.particles().size());
  // The energy the minimiser reads: 12/2 contacts a sphere, each (2/5) P(delta) delta (SPEC 1).
  const double lattice_energy =
      6.0 * static_cast<double>(engine.particles().size()) * 0.4 * hertz_force(overlap) * overlap;
  CHECK_THAT(normal_spring_energy(engine), WithinRel(lattice_energy, 3e-4));
  CHECK_THAT(normal_spring_energy(engine), WithinRel(elastic_energy(engine), 1e-12));
}

TEST_CASE("a frictionless packing at the largest p0 reaches every tolerance without a blow-up", "[dem][stress][pack]") {
  // At the bound the mean overlap is a quarter of the blow-up limit: a minimiser step of ten
  // mean overlaps would close a contact past it. 200 spheres blew up so before the step was
  // also held to the room the largest overlap leaves.
  PreparationOptions options;
  options.particles = 200;
  options.preparation_friction = 0.0;
  options.pressure = largest_preparation_pressure(options);
  const PreparationResult result = prepare_packing(options);
  check_every_tolerance(result, options.pressure);
}
