// The rigidity counts (SPEC 10) on networks whose answer is known by construction: the FCC
// crystal (rigid both ways), with a vacancy, with a rattler in an octahedral hole, with a small
// sphere held by two contacts (one rolling mechanism); random networks against a dense SVD.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "granmod/base/errors.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/rigidity.hpp"
#include "scenes.hpp"

using namespace granmod;
using namespace granmod::dem;

namespace {

constexpr double sphere_radius = test::paper_radius;
const double nearest = 2 * sphere_radius * (1 - 1e-4);  // every nearest neighbour pressed a little
const double cube_edge = nearest * std::sqrt(2.0);      // the cubic cell's edge

RigidityReport counts(const Scene& scene, ConstraintLaw law) {
  RigidityOptions options;
  options.law = law;
  return rigidity(measure_scene(scene), options);
}

// The centre of the octahedral hole between six spheres of test::fcc's first cubic cell.
Vec3 octahedral_hole() { return {0.75 * cube_edge, 0.25 * cube_edge, 0.25 * cube_edge}; }

void add_sphere(Scene& scene, Vec3 position, double r) {
  scene.particles.resize(scene.particles.size() + 1);
  scene.particles.position.back() = position;
  scene.particles.radius.back() = r;
}

// A small sphere in the hole moved by t (1, 1, 0) towards two of its six neighbours, sized to
// press on those two only; the two normals meet at about 118 degrees, off a diameter.
Scene fcc_with_roller() {
  Scene scene = test::fcc(2, sphere_radius, nearest);
  const double t = 0.1 * cube_edge;
  const Vec3 centre = octahedral_hole() + Vec3{t, t, 0};
  const double reach = std::hypot(0.5 * cube_edge - t, t);  // to the +x and +y neighbours
  add_sphere(scene, centre, reach - sphere_radius + 1e-3 * sphere_radius);
  return scene;
}

// The rigidity matrix of SPEC 10 written out densely, and its rank by SVD.
Eigen::Index dense_rank(const ContactGeometry& g, ConstraintLaw law) {
  const int per = law == ConstraintLaw::no_slip ? 6 : 3;
  std::vector<Eigen::RowVectorXd> rows;
  for (const auto& c : g.contacts) {
    const Eigen::Vector3d n(c.normal.x, c.normal.y, c.normal.z);
    for (int k = 0; k < 3; ++k) {
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(per * static_cast<Eigen::Index>(g.particles));
      const bool normal_only = per == 3 || c.sliding;
      const Eigen::Vector3d e = normal_only ? n : Eigen::Vector3d::Unit(k);
      row.segment<3>(per * c.first) = -e.transpose();
      row.segment<3>(per * c.second) = e.transpose();
      if (!normal_only) {
        const Eigen::Vector3d rolling =
            n.cross(Eigen::Vector3d::Unit(k));  // e_k . (n x rho) = (e_k x n) . rho, negated
        row.segment<3>(per * c.first + 3) = -rolling.transpose();
        row.segment<3>(per * c.second + 3) = -rolling.transpose();
      }
      rows.push_back(row);
      if (normal_only) break;
    }
  }
  Eigen::MatrixXd c(static_cast<Eigen::Index>(rows.size()), per * static_cast<Eigen::Index>(g.particles));
  for (std::size_t r = 0; r < rows.size(); ++r) c.row(static_cast<Eigen::Index>(r)) = rows[r];
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(c);
  svd.setThreshold(1e-10);
  return svd.rank();
}

}  // namespace

TEST_CASE("an FCC crystal has no mechanism under either law, and 3N + 3 or 12N + 3 self-stresses", "[dem][rigidity]") {
  const Scene crystal = test::fcc(2, sphere_radius, nearest);
  const std::size_t n = crystal.particles.size();
  const auto frictionless = counts(crystal, ConstraintLaw::frictionless);
  CHECK(frictionless.whole.contacts == 6 * n);
  CHECK(frictionless.whole.degrees_of_freedom == 3 * n);
  CHECK(frictionless.whole.rank == 3 * n - 3);
  CHECK(frictionless.whole.mechanisms == 0);
  CHECK(frictionless.whole.self_stresses == 3 * n + 3);
  CHECK(frictionless.whole.maxwell_count == -static_cast<std::int64_t>(3 * n));
  CHECK(frictionless.backbone.particles == n);
  CHECK(frictionless.isostatic_z == 6.0);
  // The rank is well separated from round-off: the smallest live pivot is O(1).
  CHECK(frictionless.whole.smallest_pivot > 1e3 * frictionless.whole.tolerance_used);
  const auto no_slip = counts(crystal, ConstraintLaw::no_slip);
  CHECK(no_slip.whole.constraints == 18 * n);
  CHECK(no_slip.whole.degrees_of_freedom == 6 * n);
  CHECK(no_slip.whole.mechanisms == 0);
  CHECK(no_slip.whole.self_stresses == 12 * n + 3);
  CHECK(no_slip.isostatic_z == 4.0);
  CHECK(no_slip.sliding_rule.find("no friction") != std::string::npos);
}

TEST_CASE("a vacancy leaves the FCC crystal rigid, with 12 self-stresses fewer frictionless", "[dem][rigidity]") {
  Scene crystal = test::fcc(2, sphere_radius, nearest);
  const std::size_t n = crystal.particles.size();
  crystal.particles.position.erase(crystal.particles.position.begin());
  crystal.particles.resize(n - 1);
  const auto frictionless = counts(crystal, ConstraintLaw::frictionless);
  CHECK(frictionless.whole.contacts == 6 * n - 12);
  CHECK(frictionless.whole.mechanisms == 0);
  CHECK(frictionless.whole.self_stresses == 3 * n - 6);
  const auto no_slip = counts(crystal, ConstraintLaw::no_slip);
  CHECK(no_slip.whole.mechanisms == 0);
  CHECK(no_slip.whole.self_stresses == 12 * n - 27);
}

TEST_CASE("a rattler carries 3 mechanisms frictionless and 6 no-slip, none on the backbone", "[dem][rigidity]") {
  Scene scene = test::fcc(2, sphere_radius, nearest);
  add_sphere(scene, octahedral_hole(), 0.1 * nearest);  // the hole's sphere_radius is 0.207 nearest
  const auto frictionless = counts(scene, ConstraintLaw::frictionless);
  CHECK(frictionless.whole.mechanisms == 3);
  CHECK(frictionless.backbone.mechanisms == 0);
  CHECK(frictionless.backbone.particles == scene.particles.size() - 1);
  CHECK(frictionless.mechanism_classes.on_rattlers == 3);
  const auto no_slip = counts(scene, ConstraintLaw::no_slip);
  CHECK(no_slip.whole.mechanisms == 6);
  CHECK(no_slip.mechanism_classes.on_rattlers == 6);
  CHECK(no_slip.mechanism_classes.extended == 0);
}

TEST_CASE("a sphere held by two contacts off a diameter is one rolling mechanism", "[dem][rigidity]") {
  const Scene scene = fcc_with_roller();
  const auto state = measure_scene(scene);
  std::size_t on_roller = 0;
  for (const auto& c : state.contacts)
    on_roller += c.first == scene.particles.size() - 1 || c.second == scene.particles.size() - 1;
  REQUIRE(on_roller == 2);
  const auto no_slip = counts(scene, ConstraintLaw::no_slip);
  CHECK(no_slip.backbone.particles == scene.particles.size());  // two frictional contacts: not a rattler
  CHECK(no_slip.whole.mechanisms == 1);
  CHECK(no_slip.mechanism_classes.rollers == 1);
  CHECK(no_slip.mechanism_classes.extended == 0);
  // Frictionless, the sphere has 2 constraints on 3 translations: a rattler with one mechanism.
  const auto frictionless = counts(scene, ConstraintLaw::frictionless);
  CHECK(frictionless.whole.mechanisms == 1);
  CHECK(frictionless.mechanism_classes.on_rattlers == 1);
  CHECK(frictionless.backbone.mechanisms == 0);
}

TEST_CASE("the sparse QR's rank equals a dense SVD's on random networks with sliding contacts", "[dem][rigidity]") {
  std::mt19937_64 random(11);
  std::normal_distribution<double> gaussian;
  std::uniform_int_distribution<std::uint32_t> pick(0, 11);
  for (int trial = 0; trial < 12; ++trial) {
    ContactGeometry g;
    g.particles = 12;
    const int contacts = 8 + 3 * trial;
    for (int c = 0; c < contacts; ++c) {
      const std::uint32_t a = pick(random);
      std::uint32_t b = pick(random);
      while (b == a) b = pick(random);
      Vec3 n{gaussian(random), gaussian(random), gaussian(random)};
      n = (1.0 / norm(n)) * n;
      g.contacts.push_back({a, b, n, c % 4 == 0});
    }
    for (const auto law : {ConstraintLaw::frictionless, ConstraintLaw::no_slip}) {
      RigidityOptions options;
      options.law = law;
      const auto report = rigidity(g, options);
      const auto rank = static_cast<std::size_t>(dense_rank(g, law));
      INFO("trial " << trial << ", " << to_string(law));
      CHECK(report.whole.rank == rank);
      CHECK(report.whole.mechanisms == report.whole.degrees_of_freedom - rank - 3);
      CHECK(report.whole.self_stresses == report.whole.constraints - rank);
    }
  }
}

TEST_CASE("rigidity refuses a normal that is not a unit vector and an index out of range", "[dem][rigidity]") {
  ContactGeometry g;
  g.particles = 2;
  g.contacts.push_back({0, 1, {1, 1, 0}, false});
  CHECK_THROWS_AS(rigidity(g), InvalidArgument);
  g.contacts[0] = {0, 2, {1, 0, 0}, false};
  CHECK_THROWS_AS(rigidity(g), InvalidArgument);
  CHECK_THROWS_AS(rigidity(ContactGeometry{}), InvalidArgument);
}
