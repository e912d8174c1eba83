// The DEM against analytic answers (SPEC 7): Hertz collision, Mindlin loading and unloading,
// the Coulomb cap, frame rotation, energy, invariances, the FCC lattice, the virial.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <span>

#include <omp.h>

#include "granmod/base/errors.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/state_measures.hpp"
#include "scenes.hpp"

using namespace granmod::dem;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using granmod::test::fcc;
using granmod::test::jittered_fcc;
using granmod::test::paper_radius;
using granmod::test::two_spheres;

TEST_CASE("head-on Hertz collision: maximum overlap, duration, restitution", "[dem][hertz]") {
  const double v0 = 0.5;  // approach speed, m/s
  Scene scene = two_spheres(paper_radius, 1e-7, 20 * paper_radius);
  scene.particles.velocity[0] = {v0 / 2, 0, 0};
  scene.particles.velocity[1] = {-v0 / 2, 0, 0};
  Engine<FrictionlessHertz> engine(scene, {});
  // k in P = k delta^(3/2) for identical spheres: (4/3) E* sqrt(R*) = (2/3) mu d^(1/2) / (1 - nu).
  const double mu = 29e9, nu = 0.2, d = 2 * paper_radius;
  const double k = 2.0 / 3.0 * mu * std::sqrt(d) / (1 - nu);
  const double mass = 2500.0 * 4.0 / 3.0 * std::numbers::pi * paper_radius * paper_radius * paper_radius;
  const double delta_max = std::pow(5 * (mass / 2) * v0 * v0 / (4 * k), 0.4);
  const double duration = 2.9432 * delta_max / v0;
  const double dt = duration / 4000;
  double max_overlap = 0.0, touch_time = -1.0, release_time = -1.0, time = 0.0;
  for (int step = 0; step < 20000 && release_time < 0; ++step) {
    engine.step(dt);
    time += dt;
    const auto contacts = granmod::dem::contacts(engine);
    if (!contacts.empty()) {
      if (touch_time < 0) touch_time = time;
      max_overlap = std::max(max_overlap, contacts[0].overlap);
    } else if (touch_time >= 0) {
      release_time = time;
    }
  }
  REQUIRE(release_time > 0);
  CHECK_THAT(max_overlap, WithinRel(delta_max, 1e-4));
  CHECK_THAT(release_time - touch_time, WithinRel(duration, 1e-3));  // resolved to dt/t_c
  const double separation_speed = engine.particles().velocity[1].x - engine.particles().velocity[0].x;
  CHECK_THAT(separation_speed / v0, WithinRel(1.0, 1e-6));  // restitution 1, undamped
}

namespace {

// Moves sphere 1 along a circle about sphere 0 (the overlap stays fixed) by arc `step`, with the
// velocity that makes the move, and returns the tangential force on sphere 1.
Vec3 orbit(Engine<HertzMindlinCoulomb>& engine, double& angle, double step, double distance, double dt) {
  const Vec3 centre = engine.particles().position[0];
  angle += step / distance;
  engine.positions()[1] = centre + Vec3{distance * std::cos(angle), distance * std::sin(angle), 0};
  engine.velocities()[1] = Vec3{-std::sin(angle), std::cos(angle), 0} * (step / dt);
  engine.compute_forces(dt);
  return contacts(engine).at(0).tangential_force;
}

}  // namespace

TEST_CASE("one Mindlin contact: bilinear loading, Coulomb cap, bilinear unloading", "[dem][mindlin]") {
  const double overlap = 2e-7;
  Scene scene = two_spheres(paper_radius, -overlap, 20 * paper_radius);
  scene.contact.friction = 0.3;
  Engine<HertzMindlinCoulomb> engine(scene, {});
  const double mu = 29e9, nu = 0.2, d = 2 * paper_radius;
  // SPEC 1 by hand: K_T = 2 mu d^1/2 delta^1/2 / (2 - nu), P = (2/3) mu d^1/2 delta^3/2 / (1 - nu).
  const double kt = 2 * mu * std::sqrt(d * overlap) / (2 - nu);
  const double p = 2.0 / 3.0 * mu * std::sqrt(d) * std::pow(overlap, 1.5) / (1 - nu);
  const double cap = 0.3 * p;
  const double distance = 2 * paper_radius - overlap;
  const double du = cap / kt / 50;  // 50 steps to reach the cap
  double angle = 0.0, travelled = 0.0;
  for (int s = 1; s <= 30; ++s) {
    const Vec3 t = orbit(engine, angle, du, distance, 1e-6);
    travelled += du;
    // Elastic branch: |T| = K_T u, pointing against the motion (force on the moving sphere).
    CHECK_THAT(norm(t), WithinRel(kt * travelled, 1e-9));
    CHECK(dot(t, Vec3{-std::sin(angle), std::cos(angle), 0}) < 0);
  }
  for (int s = 0; s < 40; ++s) orbit(engine, angle, du, distance, 1e-6);
  const Vec3 capped = contacts(engine).at(0).tangential_force;
  CHECK_THAT(norm(capped), WithinRel(cap, 1e-12));
  // Reverse: the force falls at the elastic slope from the cap, through zero, to -cap.
  for (int s = 1; s <= 100; ++s) {
    const Vec3 t = orbit(engine, angle, -du, distance, 1e-6);
    const double expected = std::clamp(cap - kt * du * s, -cap, cap);
    const double signed_magnitude = -dot(t, Vec3{-std::sin(angle), std::cos(angle), 0});
    CHECK_THAT(signed_magnitude, WithinAbs(expected, 1e-9 * cap));
  }
}

TEST_CASE("a rigid rotation of the pair keeps |T| and turns T with the pair", "[dem][mindlin]") {
  const double overlap = 2e-7;
  Scene scene = two_spheres(paper_radius, -overlap, 20 * paper_radius);
  scene.contact.friction = 0.5;
  Engine<HertzMindlinCoulomb> engine(scene, {});
  double angle = 0.0;
  const double distance = 2 * paper_radius - overlap;
  orbit(engine, angle, 1e-8, distance, 1e-6);  // load the spring a little
  engine.zero_velocities();
  const Vec3 loaded = contacts(engine).at(0).tangential_force;
  // Rotate both spheres about their midpoint by 30 degrees in 300 steps, as a rigid body:
  // centre velocities Omega x (x - c) and both spins Omega, so the contact point does not slip.
  const Vec3 c = 0.5 * (engine.particles().position[0] + engine.particles().position[1]);
  const double total = std::numbers::pi / 6, dt = 1e-6;
  const Vec3 omega{0, 0, total / (300 * dt)};
  double turned = 0.0;
  for (int s = 0; s < 300; ++s) {
    turned += total / 300;
    for (int i = 0; i < 2; ++i) {
      const Vec3 arm0 = engine.particles().position[i] - c;
      const double ca = std::cos(total / 300), sa = std::sin(total / 300);
      const Vec3 arm{ca * arm0.x - sa * arm0.y, sa * arm0.x + ca * arm0.y, arm0.z};
      engine.positions()[i] = c + arm;
      engine.velocities()[i] = cross(omega, arm);
      engine.angular_velocities()[i] = omega;
    }
    engine.compute_forces(dt);
  }
  const Vec3 t = contacts(engine).at(0).tangential_force;
  CHECK_THAT(norm(t), WithinRel(norm(loaded), 1e-9));
  const Vec3 turned_loaded{std::cos(turned) * loaded.x - std::sin(turned) * loaded.y,
                           std::sin(turned) * loaded.x + std::cos(turned) * loaded.y, loaded.z};
  CHECK_THAT(dot(t, turned_loaded) / norm_squared(loaded), WithinRel(1.0, 1e-6));
}

namespace {

// Largest relative change of kinetic + elastic energy over 200 / dt_fraction steps of
// dt_fraction sqrt(m*/K_N), from a jittered FCC block with random velocities (and spins).
template <class Model>
double energy_drift(double jitter, double spin_rate, std::uint64_t seed, double dt_fraction) {
  Scene scene = jittered_fcc(2, paper_radius, 1.98 * paper_radius, jitter, 5);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> speed(0.0, 0.01), spin(0.0, spin_rate);
  for (auto& v : scene.particles.velocity) v = {speed(rng), speed(rng), speed(rng)};
  if (spin_rate > 0) {
    for (auto& w : scene.particles.angular_velocity) w = {spin(rng), spin(rng), spin(rng)};
  }
  Engine<Model> engine(scene, {});
  const double dt = dt_fraction * engine.critical_time_step();
  const double start = kinetic_energy(engine) + elastic_energy(engine);
  double worst = 0.0;
  for (int s = 0; s < static_cast<int>(200 / dt_fraction); ++s) {
    engine.step(dt);
    worst = std::max(worst, std::abs(kinetic_energy(engine) + elastic_energy(engine) - start) / start);
  }
  return worst;
}

}  // namespace

TEST_CASE("energy is conserved to second order without damping or sliding", "[dem][energy]") {
  const double coarse = energy_drift<FrictionlessHertz>(0.02 * paper_radius, 0.0, 6, 0.1);
  const double fine = energy_drift<FrictionlessHertz>(0.02 * paper_radius, 0.0, 6, 0.05);
  INFO("relative energy error " << coarse << " at dt = 0.1 t*, " << fine << " at 0.05 t*");
  CHECK(coarse < 5e-3);
  CHECK(coarse / fine > 3.0);  // second order: 4 in the limit
}

TEST_CASE("with tangential springs and no sliding, energy stays within the law's own drift", "[dem][energy]") {
  // The incremental Mindlin law dT = K_T(delta) du is not exactly conservative when K_T
  // changes along the path (Elata & Berryman 1996): measured here, about 7e-4 of the energy
  // over 2000 steps whatever the time step, so this is the law, not the integrator. The test
  // bounds it, about a state whose contacts all stay closed (jitter 0.002 R, overlaps 0.02 R);
  // a wrong sign in the torques or the spring update gives errors of order one.
  const double coarse = energy_drift<HertzMindlinNoSlip>(0.002 * paper_radius, 50.0, 8, 0.1);
  const double fine = energy_drift<HertzMindlinNoSlip>(0.002 * paper_radius, 50.0, 8, 0.05);
  INFO("relative energy error " << coarse << " at dt = 0.1 t*, " << fine << " at 0.05 t*");
  CHECK(coarse < 2e-3);
  CHECK(fine < 2e-3);
}

TEST_CASE("forces do not change under rigid translation or a change of periodic image", "[dem][invariance]") {
  const Scene base = jittered_fcc(2, paper_radius, 1.97 * paper_radius, 0.03 * paper_radius, 9);
  Engine<FrictionlessHertz> reference(base, {});
  Scene moved = base;
  const Vec3 offset{0.37 * paper_radius, -1.3 * paper_radius, 2.1 * paper_radius};
  for (auto& x : moved.particles.position) x += offset;
  const Vec3 lattice_a{moved.cell.lattice().m[0][0], 0, 0};
  moved.particles.position[3] += lattice_a;  // another image of particle 3
  moved.particles.position[5] -= 2.0 * lattice_a;
  Engine<FrictionlessHertz> translated(moved, {});
  const double scale = balance(reference).mean_normal_force;
  for (std::size_t i = 0; i < base.particles.size(); ++i) {
    CHECK_THAT(norm(translated.forces()[i] - reference.forces()[i]) / scale, WithinAbs(0.0, 1e-9));
  }
  CHECK(contact_count(translated) == contact_count(reference));
}

TEST_CASE("FCC lattice: stress equals 2 sqrt(2) P / l^2 and forces balance", "[dem][fcc]") {
  const double spacing = 2 * paper_radius * (1 - 1e-3);
  Engine<FrictionlessHertz> engine(fcc(3, paper_radius, spacing), {});
  const double overlap = 2 * paper_radius - spacing;
  const double p_contact = 2.0 / 3.0 * 29e9 * std::sqrt(2 * paper_radius) * std::pow(overlap, 1.5) / 0.8;
  // 12 contacts per sphere with sum n n = 4 I, V = N l^3 / sqrt(2): p = 2 sqrt(2) P / l^2.
  const double pressure = 2 * std::sqrt(2.0) * p_contact / (spacing * spacing);
  const Mat3 stress = contact_stress(engine);
  CHECK(contact_count(engine) == 12 * 108 / 2);
  for (int a = 0; a < 3; ++a) {
    CHECK_THAT(stress.m[a][a], WithinRel(pressure, 1e-12));
    for (int b = 0; b < 3; ++b) {
      if (a != b) CHECK_THAT(stress.m[a][b], WithinAbs(0.0, 1e-12 * pressure));
    }
  }
  CHECK(balance(engine).ratio() < 1e-9);  // rounding of positions ~1e-3 m against overlaps ~1e-7 m
}

TEST_CASE("contact stress equals the virial of an isolated cluster", "[dem][virial]") {
  // A jittered 2x2x2 FCC block in a cell twice its size: no contact crosses the boundary, so
  // sum_c f l = sum_i F_i x_i with the particle forces summed separately.
  Scene block = jittered_fcc(2, paper_radius, 1.98 * paper_radius, 0.01 * paper_radius, 3);
  const double edge = block.cell.lattice().m[0][0];
  block.cell = Cell::cube(2.5 * edge);
  Engine<HertzMindlinCoulomb> engine(block, {});
  Mat3 virial;
  for (std::size_t i = 0; i < block.particles.size(); ++i) {
    virial = virial + outer(engine.forces()[i], engine.particles().position[i]);
  }
  virial = (1.0 / engine.scene().cell.volume()) * virial;
  const Mat3 stress = contact_stress(engine);
  const double scale = std::abs(stress.trace());
  REQUIRE(scale > 0);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) CHECK_THAT(stress.m[a][b], WithinAbs(virial.m[a][b], 1e-12 * scale));
}

TEST_CASE("viscous and local damping take energy out of a collision", "[dem][damping]") {
  auto rebound = [](double normal_ratio, double local) {
    Scene scene = two_spheres(paper_radius, 1e-7, 20 * paper_radius);
    scene.particles.velocity[0] = {0.25, 0, 0};
    scene.particles.velocity[1] = {-0.25, 0, 0};
    scene.contact.normal_damping_ratio = normal_ratio;
    scene.contact.local_damping = local;
    Engine<FrictionlessHertz> engine(scene, {});
    for (int s = 0; s < 20000; ++s) engine.step(2e-9);
    return (engine.particles().velocity[1].x - engine.particles().velocity[0].x) / 0.5;
  };
  CHECK_THAT(rebound(0.0, 0.0), WithinRel(1.0, 1e-6));
  const double viscous = rebound(0.1, 0.0), local = rebound(0.0, 0.3);
  CHECK(viscous > 0.3);
  CHECK(viscous < 0.95);
  CHECK(local > 0.0);
  CHECK(local < 0.95);
  CHECK(rebound(0.3, 0.0) < viscous);  // more damping, less rebound
}

TEST_CASE("a blow-up stops with one line naming the contact", "[dem][blowup]") {
  Scene scene = two_spheres(paper_radius, -0.2 * paper_radius, 20 * paper_radius);  // 10 % of R_i + R_j
  CHECK_THROWS_AS(Engine<FrictionlessHertz>(scene, {}), BlowUp);
  CHECK_THROWS_WITH(Engine<FrictionlessHertz>(scene, {}), Catch::Contains("contact (0, 1)"));
}

TEST_CASE("runaway kinetic energy stops the run naming the particle", "[dem][blowup]") {
  Scene scene = two_spheres(paper_radius, 0.5 * paper_radius, 20 * paper_radius);
  // Particle 1 at 0.2 R per step of 1e-8 s: far past the limit of 0.1 R.
  scene.particles.velocity.assign(2, {});
  scene.particles.angular_velocity.assign(2, {});
  scene.particles.velocity[1] = {0.0, 0.2 * paper_radius / 1e-8, 0.0};
  Engine<FrictionlessHertz> engine(scene, {});
  CHECK_THROWS_WITH(engine.step(1e-8), Catch::Contains("runaway kinetic energy: particle 1"));
  // A NaN velocity is a runaway too.
  scene.particles.velocity[1] = {std::nan(""), 0.0, 0.0};
  Engine<FrictionlessHertz> broken(scene, {});
  CHECK_THROWS_AS(broken.step(1e-8), BlowUp);
  // Just below the limit nothing happens.
  scene.particles.velocity[1] = {0.0, 0.09 * paper_radius / 1e-8, 0.0};
  Engine<FrictionlessHertz> fast(scene, {});
  CHECK_NOTHROW(fast.step(1e-8));
}

TEST_CASE("a blow-up inside a multi-step advance throws where step-by-step stepping does", "[dem][blowup]") {
  // A head-on collision at 200 m/s: the overlap passes 5 % of R_i + R_j (the Hertz maximum of
  // the first test's formula is 0.14 R) some 60 steps of 1 ns in, each moving a sphere 1e-3 R.
  Scene scene = two_spheres(paper_radius, 0.0, 20 * paper_radius);
  scene.particles.velocity = {{100.0, 0.0, 0.0}, {-100.0, 0.0, 0.0}};
  scene.particles.angular_velocity.assign(2, {});
  for (int threads : {1, 2}) {
    EngineOptions options;
    options.threads = threads;
    Engine<FrictionlessHertz> stepped(scene, options), advanced(scene, options);
    std::string stepped_message, advanced_message;
    try {
      for (int s = 0; s < 1000; ++s) stepped.step(1e-9);
    } catch (const BlowUp& error) {
      stepped_message = error.what();
    }
    try {
      advanced.advance(1e-9, 1000);
    } catch (const BlowUp& error) {
      advanced_message = error.what();
    }
    CHECK_THAT(stepped_message, Catch::Contains("overlap of contact (0, 1)"));
    CHECK(advanced_message == stepped_message);
    CHECK(advanced.force_evaluations() == stepped.force_evaluations());
    CHECK(stepped.force_evaluations() > 20);
    CHECK(stepped.force_evaluations() < 1000);
  }
  // A runaway in the first drift, with one thread and with two.
  scene.particles.velocity[1] = {0.0, 0.2 * paper_radius / 1e-8, 0.0};
  for (int threads : {1, 2}) {
    EngineOptions options;
    options.threads = threads;
    Engine<FrictionlessHertz> engine(scene, options);
    CHECK_THROWS_WITH(engine.advance(1e-8, 10), Catch::Contains("runaway kinetic energy: particle 1"));
  }
}

TEST_CASE("results are bitwise identical for one, two, three and eight threads, step by step or in one advance",
          "[dem][threads]") {
  // One thread sums each particle's pair forces as it goes; several threads do so for the
  // particles only they touch and through slots for the others, with a partition
  // that follows each thread's measured speed. All must agree bit for bit (same order of
  // additions), whatever the partition.
  Scene scene = jittered_fcc(6, paper_radius, 1.98 * paper_radius, 0.02 * paper_radius, 4);
  scene.contact.friction = 0.5;
  auto same_bits = [](std::span<const Vec3> a, std::span<const Vec3> b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
  };
  EngineOptions one;
  Engine<HertzMindlinCoulomb> reference(scene, one);
  for (int s = 0; s < 200; ++s) reference.step(1e-8);
  REQUIRE(contact_count(reference) > scene.particles.size());
  auto check_same = [&](const Engine<HertzMindlinCoulomb>& engine) {
    CHECK(same_bits(reference.particles().position, engine.particles().position));
    CHECK(same_bits(reference.particles().velocity, engine.particles().velocity));
    CHECK(same_bits(reference.particles().angular_velocity, engine.particles().angular_velocity));
    CHECK(same_bits(reference.forces(), engine.forces()));
    CHECK(same_bits(reference.torques(), engine.torques()));
  };
  // Eight threads make slabs thinner than a contact's reach: a particle then gets forces from
  // up to three other threads (the first one's summed in one slot, the others' pair by pair).
  for (int threads : {2, 3, 8}) {
    for (int rebalance_interval : {0, 1, 50}) {  // fixed partition, a new one every step, the default
      EngineOptions options;
      options.threads = threads;
      options.rebalance_interval = rebalance_interval;
      Engine<HertzMindlinCoulomb> engine(scene, options);
      for (int s = 0; s < 200; ++s) engine.step(1e-8);
      check_same(engine);
      // All the steps at once: one pass between evaluations, one parallel region.
      Engine<HertzMindlinCoulomb> advanced(scene, options);
      advanced.advance(1e-8, 150);
      advanced.advance(1e-8, 50);
      check_same(advanced);
    }
  }
  Engine<HertzMindlinCoulomb> advanced_alone(scene, one);
  advanced_alone.advance(1e-8, 200);
  check_same(advanced_alone);
  // Where OpenMP gives the engine a team of another size (here one: no active parallel
  // levels allowed, as inside a parallel region with nesting off), it does each thread's
  // share in turn.
  EngineOptions two;
  two.threads = 2;
  Engine<HertzMindlinCoulomb> single_team(scene, two);
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(0);
  for (int s = 0; s < 100; ++s) single_team.step(1e-8);
  single_team.advance(1e-8, 100);
  omp_set_max_active_levels(levels);
  check_same(single_team);
}
