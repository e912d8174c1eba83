// Preparation (SPEC 5): a 500-sphere packing reaches every tolerance, the frictionless one is
// isostatic (Z* close to 6), Z falls as the preparation friction grows; the packing file
// round-trips the state, springs included.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numbers>
#include <string>

#include "granmod/base/errors.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/prepare.hpp"

using namespace granmod::dem;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

const PreparationResult& packing_with(double friction) {
  static std::map<double, PreparationResult> made;
  auto it = made.find(friction);
  if (it == made.end()) {
    PreparationOptions options;
    options.particles = 500;
    options.pressure = 1e5;
    options.preparation_friction = friction;
    options.seed = 3;
    it = made.emplace(friction, prepare_packing(options)).first;
  }
  return it->second;
}

}  // namespace

TEST_CASE("a 500-sphere frictional packing reaches every tolerance", "[dem][pack]") {
  const auto& result = packing_with(0.3);
  const Measurement& m = result.measurement;
  CHECK(result.converged);
  CHECK(std::abs(m.pressure - 1e5) / 1e5 <= 1e-3);
  CHECK(m.deviatoric_over_p <= 1e-3);
  CHECK(m.unbalanced_force_ratio <= 1e-4);
  CHECK(m.unbalanced_torque_ratio <= 1e-4);
  CHECK(m.kinetic_stress.trace() == 0.0);  // velocities zeroed at the end
  CHECK(m.solid_fraction > 0.55);
  CHECK(m.solid_fraction < 0.65);
}

TEST_CASE("frictionless preparation is isostatic and Z falls as mu_prep grows", "[dem][pack]") {
  const auto& smooth = packing_with(0.0);
  CHECK(smooth.converged);
  CHECK(smooth.contact_law == ContactLaw::frictionless_hertz);
  CHECK(std::string(to_string(smooth.contact_law)) == "hertz");
  // Frictionless isostaticity Z* = 6 (SPEC 5): a finite packing at 100 kPa sits a little above.
  CHECK(smooth.measurement.coordination.z_star > 6.0);
  CHECK(smooth.measurement.coordination.z_star < 6.4);
  const double z0 = smooth.measurement.coordination.z;
  const double z03 = packing_with(0.3).measurement.coordination.z;
  const double z1 = packing_with(1.0).measurement.coordination.z;
  INFO("Z = " << z0 << ", " << z03 << ", " << z1 << " for mu_prep = 0, 0.3, 1");
  CHECK(z0 > z03);
  CHECK(z03 > z1);
  CHECK(z1 > 3.5);  // the frictional isostatic limit is 4 for Z*; Z counts the rattlers too
  CHECK(packing_with(1.0).converged);
}

TEST_CASE("the packing file round-trips positions, springs and measures", "[dem][file]") {
  const auto& result = packing_with(0.3);
  const std::string path = "granmod_test_packing.json";
  const Engine<HertzMindlinCoulomb> original(result.scene, {});
  write_packing(path, measured(original), R"({"command": "test"})");
  const PackingData data = read_packing(path);
  std::remove(path.c_str());
  const Scene written = original.snapshot();
  REQUIRE(data.scene.particles.size() == written.particles.size());
  for (std::size_t i = 0; i < data.scene.particles.size(); ++i) {
    CHECK(data.scene.particles.position[i].x == written.particles.position[i].x);
    CHECK(data.scene.particles.radius[i] == written.particles.radius[i]);
    CHECK(data.scene.particles.id[i] == written.particles.id[i]);
  }
  CHECK(data.scene.history.size() == contact_count(original));
  const Engine<HertzMindlinCoulomb> reloaded(data.scene, {});
  const Mat3 a = contact_stress(original), b = contact_stress(reloaded);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) CHECK_THAT(b.m[r][c], WithinAbs(a.m[r][c], 1e-12 * a.trace()));
  // Springs are projected on the tangent plane again when loaded: the last bits may move.
  CHECK_THAT(measure(reloaded).unbalanced_force_ratio, WithinAbs(measure(original).unbalanced_force_ratio, 1e-9));
}

TEST_CASE("bad packing files and options are refused", "[dem][file]") {
  CHECK_THROWS_AS(read_packing("no-such-file.json"), granmod::InvalidArgument);
  {
    std::FILE* f = std::fopen("granmod_bad.json", "w");
    std::fputs("{\"format\": \"something-else\"}", f);
    std::fclose(f);
  }
  CHECK_THROWS_WITH(read_packing("granmod_bad.json"), Catch::Contains("not a granmod packing"));
  std::remove("granmod_bad.json");
  PreparationOptions options;
  options.preparation_friction = -0.1;
  CHECK_THROWS_AS(prepare_packing(options), granmod::InvalidArgument);
  CHECK_THROWS_AS(random_gas(10, 1e-4, 0.6, 1), granmod::InvalidArgument);
  options.preparation_friction = 0.3;
  options.pressure = 1.01 * largest_preparation_pressure(options);
  CHECK_THROWS_WITH(prepare_packing(options), Catch::Contains("blow-up limit"));
}

TEST_CASE("a preparation's options are checked in one place, each refusal naming the option and its range", "[dem]") {
  // Each option just outside its documented range, and just inside.
  auto refused_option = [](const std::function<void(PreparationOptions&)>& edit) {
    PreparationOptions options;
    edit(options);
    try {
      validate_preparation_options(options);
    } catch (const PreparationOptionError& error) {
      CHECK(std::string(error.what()) == error.option + ": " + error.requirement + ", got " + error.value);
      return error.option;
    }
    return std::string("accepted");
  };
  CHECK(refused_option([](PreparationOptions&) {}) == "accepted");
  CHECK(refused_option([](PreparationOptions& o) { o.particles = smallest_packing - 1; }) == "n");
  CHECK(refused_option([](PreparationOptions& o) { o.particles = smallest_packing; }) == "accepted");
  CHECK(refused_option([](PreparationOptions& o) { o.particles = 100'000'001; }) == "n");
  CHECK(refused_option([](PreparationOptions& o) { o.pressure = 0; }) == "p0");
  CHECK(refused_option([](PreparationOptions& o) { o.pressure = std::nan(""); }) == "p0");
  CHECK(refused_option([](PreparationOptions& o) { o.pressure = largest_preparation_pressure(o); }) == "accepted");
  CHECK(refused_option([](PreparationOptions& o) { o.pressure = 1.0001 * largest_preparation_pressure(o); }) == "p0");
  CHECK(refused_option([](PreparationOptions& o) { o.preparation_friction = -1e-9; }) == "mu_prep");
  CHECK(refused_option([](PreparationOptions& o) { o.preparation_friction = 100; }) == "accepted");
  CHECK(refused_option([](PreparationOptions& o) { o.preparation_friction = 101; }) == "mu_prep");
  CHECK(refused_option([](PreparationOptions& o) { o.initial_solid_fraction = 0.45; }) == "phi0");
  CHECK(refused_option([](PreparationOptions& o) { o.threads = 0; }) == "threads");
  CHECK(refused_option([](PreparationOptions& o) { o.tolerances.pressure = 1; }) == "pressure_tolerance");
  CHECK(refused_option([](PreparationOptions& o) { o.tolerances.deviatoric = 0; }) == "deviatoric_tolerance");
  CHECK(refused_option([](PreparationOptions& o) { o.tolerances.unbalanced = -1e-4; }) == "unbalanced_tolerance");
  CHECK(refused_option([](PreparationOptions& o) { o.max_steps = 0; }) == "max_steps");
  CHECK(refused_option([](PreparationOptions& o) { o.stress_controlled_stretch = 0; }) == "stress_controlled_stretch");
  CHECK(refused_option([](PreparationOptions& o) { o.max_servo_iterations = 0; }) == "max_servo_iterations");
  CHECK(refused_option([](PreparationOptions& o) { o.fire_max_step_fraction = 0; }) == "fire_max_step_fraction");
  // A packing to start from takes the place of the gas: phi0 is not its business.
  PreparationOptions loaded;
  loaded.start = random_gas(20, loaded.sizes.mean_diameter / 2, 0.2, 1);
  loaded.particles = 20;
  loaded.initial_solid_fraction = 0.9;
  CHECK_NOTHROW(validate_preparation_options(loaded));
  loaded.particles = 21;
  CHECK_THROWS_WITH(validate_preparation_options(loaded), Catch::Contains("has 20 particles, not 21"));
  // The range shown is the one accepted, rounded down.
  const PreparationOptions defaults;
  CHECK(preparation_pressure_range(defaults) == "(0, 4.128e+07]");
}

TEST_CASE("the largest preparation pressure is where the mean Hertz overlap is a quarter of the blow-up limit",
          "[dem]") {
  // Worked by hand for glass (mu = 29 GPa, nu = 0.2), R = 0.1 mm: E = 2 mu (1 + nu), E* of two
  // identical spheres E / (2 (1 - nu^2)), R* = R / 2; the limit 0.05 (R_i + R_j) gives
  // delta = 0.25 * 0.05 * 2R; F = (4/3) E* sqrt(R* delta) delta; p = Z phi F / (pi d^2), Z = 6, phi = 0.64.
  const PreparationOptions options;
  const double radius = 1e-4, young = 2 * 29e9 * 1.2, effective_modulus = young / (2 * (1 - 0.04));
  const double overlap = 0.25 * 0.05 * 2 * radius;
  const double force = 4.0 / 3.0 * effective_modulus * std::sqrt(radius / 2 * overlap) * overlap;
  const double pressure = 6 * 0.64 * force / (std::numbers::pi * 4 * radius * radius);
  CHECK_THAT(largest_preparation_pressure(options), WithinRel(pressure, 1e-12));
}

namespace {

// A two-sphere packing file with one contact, its fields given as JSON text.
std::string two_sphere_file(const std::string& version, const std::string& friction, const std::string& first,
                            const std::string& second, const std::string& radius1 = "1e-4") {
  return R"({"format": "granmod-packing", "version": )" + version +
         R"(, "cell": {"lattice_rows": [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-3]]},
 "material": {"shear_modulus": 29e9, "poisson": 0.2, "density": 2500},
 "contact_parameters": {"friction": )" +
         friction +
         R"(, "normal_damping_ratio": 0, "tangential_damping_ratio": 0},
 "particles": {"id": [0, 1], "x": [1e-4, 2.999e-4], "y": [1e-4, 1e-4], "z": [1e-4, 1e-4], "radius": [1e-4, )" +
         radius1 + R"(], "vx": [0, 0], "vy": [0, 0], "vz": [0, 0], "wx": [0, 0], "wy": [0, 0], "wz": [0, 0]},
 "contacts": {"first": [)" +
         first + R"(], "second": [)" + second + R"(], "tangential_x": [0], "tangential_y": [0], "tangential_z": [0]}})";
}

std::string read_error(const std::string& text) {
  const std::string path = "granmod_bad_values.json";
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  std::string message;
  try {
    read_packing(path);
  } catch (const granmod::InvalidArgument& error) {
    message = error.what();
  }
  std::remove(path.c_str());
  return message;
}

}  // namespace

TEST_CASE("a packing file's values are checked with the rules of a scene, naming the file", "[dem][file]") {
  CHECK(read_error(two_sphere_file("1", "0.3", "0", "1")).empty());
  using Catch::Contains;
  CHECK_THAT(read_error(two_sphere_file("1", "-0.5", "0", "1")),
             Contains("granmod_bad_values.json: friction must be in [0, 100], got -0.5"));
  CHECK_THAT(read_error(two_sphere_file("1", "1e300", "0", "1")), Contains("friction must be in [0, 100]"));
  CHECK_THAT(read_error(two_sphere_file("1", "0.3", "1.5", "1")),
             Contains("contact 0: 'first' is 1.5, a particle index must be an integer in [0, 1]"));
  CHECK_THAT(read_error(two_sphere_file("1", "0.3", "0", "-1")), Contains("'second' is -1"));
  CHECK_THAT(read_error(two_sphere_file("1", "0.3", "1", "1")), Contains("contact 0 names particle 1 twice"));
  CHECK_THAT(read_error(two_sphere_file("1", "0.3", "0", "1", "-1e-4")),
             Contains("radius of particle 1 must be in [1e-09, 1000] m"));
  CHECK_THAT(read_error(two_sphere_file("\"1\"", "0.3", "0", "1")),
             Contains("packing format version \"1\", this granmod reads 1"));
  CHECK_THAT(read_error("[1, 2]"), Contains("granmod_bad_values.json: not a granmod packing file"));
  CHECK_THAT(read_error("\"granmod-packing\""), Contains("not a granmod packing file"));
}
