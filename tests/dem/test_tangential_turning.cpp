// The tangential force turning with the contact (issue 42): the linearised contact against
// central finite differences of the DEM's own contact law (contact_force, the no-slip model the
// probe runs), for a contact carrying a tangential force. With the turning terms the two agree
// to the differences' own error; without them they miss by the order |T| / l that the terms carry.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "granmod/dem/contact_force.hpp"
#include "granmod/dem/contact_model.hpp"
#include "linear_network.hpp"
#include "scenes.hpp"

using namespace granmod;
using dem::Vec3;
using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Vector12 = Eigen::Matrix<double, 12, 1>;

namespace {

Vec3 vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d eig(const Vec3& v) { return {v.x, v.y, v.z}; }

struct TestContact {
  dem::ContactState<double> state;  // at rest
  theory::HertzMindlinPair<double> material;
};

// Two spheres of unequal radii pressed along a tilted axis, the spring at 0.6 of the normal force
// in a tilted tangent direction (a frictional packing's contact near its Coulomb limit).
TestContact pressed_pair() {
  TestContact t;
  t.material = theory::identical_spheres(theory::Material::glass());
  auto& s = t.state;
  s.radius_first = 1.1 * test::paper_radius;
  s.radius_second = 0.9 * test::paper_radius;
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  s.branch = vec((s.radius_first + s.radius_second - 2e-7) * n);  // overlap 0.2 um
  const auto at_rest = dem::contact_force<dem::HertzMindlinNoSlip>(t.material, {}, s, 1.0);
  const Eigen::Vector3d tangent = n.cross(Eigen::Vector3d(1, 2, 3)).normalized();
  s.spring = vec(0.6 * at_rest.normal_force * tangent);
  return t;
}

// The generalised forces (f_i, tau_i, f_j, tau_j) of the DEM's contact law after the spheres
// moved by q (u_i, theta_i, u_j, theta_j) from rest, as one quasi-static step.
Vector12 dem_forces(const TestContact& t, const Vector12& q) {
  dem::ContactState<double> s = t.state;
  s.branch = vec(eig(s.branch) + q.segment<3>(6) - q.segment<3>(0));
  const double dt = 1.0;  // the velocities are the displacements over it
  s.velocity_first = vec(q.segment<3>(0));
  s.angular_velocity_first = vec(q.segment<3>(3));
  s.velocity_second = vec(q.segment<3>(6));
  s.angular_velocity_second = vec(q.segment<3>(9));
  const auto out = dem::contact_force<dem::HertzMindlinNoSlip>(t.material, {}, s, dt);
  Vector12 f;
  f << -eig(out.force), eig(out.torque_on_first), eig(out.force), eig(out.torque_on_second);
  return f;
}

// The linearised contact's 12 x 12 stiffness, f = f0 - K q.
Matrix12 linear_stiffness(const TestContact& t, bool turning) {
  const auto& s = t.state;
  const auto at_rest = dem::contact_force<dem::HertzMindlinNoSlip>(t.material, {}, s, 1.0);
  dem::ContactRecord record{0, 1, s.branch, at_rest.overlap, at_rest.normal_force, at_rest.force, s.spring};
  const auto pair = theory::with_radii(t.material, s.radius_first, s.radius_second);
  const auto c = dem::detail::linear_contact(record, pair, s.radius_first, s.radius_second, true, turning);
  Matrix12 k;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) k.block<3, 3>(3 * a, 3 * b) = c.block(a, b);
  return k;
}

// Central differences of the DEM's forces, column by column, each displacement component
// `step` (m or rad) on its own scale.
Matrix12 finite_differences(const TestContact& t, double step) {
  Matrix12 k;
  for (int col = 0; col < 12; ++col) {
    Vector12 q = Vector12::Zero();
    q[col] = (col % 6 < 3) ? step : step / t.state.radius_first;
    k.col(col) = -(dem_forces(t, q) - dem_forces(t, -q)) / (2 * q[col]);
  }
  return k;
}

}  // namespace

TEST_CASE("the linearised contact is the derivative of the DEM's contact law, the turning included", "[dem][linear]") {
  const TestContact t = pressed_pair();
  // At rest the law gives the recorded force: P n + T on the second sphere.
  const Vector12 f0 = dem_forces(t, Vector12::Zero());
  CHECK((f0.segment<3>(6) - eig(dem::contact_force<dem::HertzMindlinNoSlip>(t.material, {}, t.state, 1.0).force))
            .norm() == 0.0);
  // Steps 1e-12 m against an overlap of 2e-7 m: the differences' truncation error, (step /
  // overlap)^2 relative, is below rounding's, |f| eps / step ~ 1e-4 of K_T ... so compare on K's
  // own scale.
  const Matrix12 measured = finite_differences(t, 1e-12);
  const Matrix12 with_turning = linear_stiffness(t, true), without = linear_stiffness(t, false);
  const double scale = with_turning.cwiseAbs().maxCoeff();
  const double error_with = (measured - with_turning).cwiseAbs().maxCoeff() / scale;
  const double error_without = (measured - without).cwiseAbs().maxCoeff() / scale;
  // What the turning adds, on K's scale: |T| / (K l), with K ~ K_N.
  const double turning_size = (with_turning - without).cwiseAbs().maxCoeff() / scale;
  INFO("error with the turning " << error_with << ", without " << error_without << ", turning terms " << turning_size);
  CHECK(turning_size > 1e-5);
  CHECK(error_with < 1e-3 * turning_size);
  CHECK(error_without > 0.5 * turning_size);
  // The turning is not symmetric (no potential), the rest is.
  const Matrix12 springs = without;
  CHECK((springs - springs.transpose()).cwiseAbs().maxCoeff() < 1e-12 * scale);
  CHECK((with_turning - with_turning.transpose()).cwiseAbs().maxCoeff() > 0.1 * turning_size * scale);
}
