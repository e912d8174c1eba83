// The soft modes (SPEC 10) against answers written out here: the FCC crystal's spectrum from
// the closed-form dispersion of nearest-neighbour Hertz springs with their prestress term; the
// rolling instability of a sphere held by two contacts off a diameter, from the prestress
// term's work along its mechanism; the dense and the Lanczos solvers on one packing.
#include <Eigen/Dense>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "granmod/base/errors.hpp"
#include "granmod/dem/density_of_states.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/modes.hpp"
#include "granmod/dem/prepare.hpp"
#include "scenes.hpp"

using namespace granmod;
using namespace granmod::dem;

namespace {

constexpr double modes_radius = test::paper_radius;
constexpr double modes_overlap = 2e-4 * modes_radius;

// Hertz for one material and equal spheres, from SPEC 1 and 9.
struct HertzPair {
  double normal_force, normal_stiffness;
};
HertzPair hertz(const Scene& scene, double r1, double r2, double overlap) {
  const double mu = scene.material.elastic.shear_modulus(), nu = scene.material.elastic.poisson_ratio();
  const double e_star = mu / (1 - nu), r_eff = r1 * r2 / (r1 + r2);
  return {4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(overlap, 1.5), 2 * e_star * std::sqrt(r_eff * overlap)};
}

// A packing made at 100 kPa with mu_prep 0.3.
Scene frictional_packing(std::size_t particles, std::uint64_t seed) {
  PreparationOptions prep;
  prep.particles = particles;
  prep.pressure = 1e5;
  prep.preparation_friction = 0.3;
  prep.seed = seed;
  return prepare_packing(prep).scene;
}

double sphere_mass(const Scene& scene, double r) {
  return scene.material.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

// omega^2 of the n x n x n cubic-cell FCC crystal, frictionless: at each allowed wave vector the
// 3 x 3 matrix (1/m) sum over the 12 neighbours r of (K_N nn - (P/l)(I - nn)) (1 - cos k.r).
std::vector<double> fcc_spectrum(const Scene& scene, int n, double spacing) {
  const double a = spacing * std::sqrt(2.0);
  const HertzPair h = hertz(scene, modes_radius, modes_radius, 2 * modes_radius - spacing);
  const double m = sphere_mass(scene, modes_radius);
  std::vector<Eigen::Vector3d> neighbours;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (std::abs(x) + std::abs(y) + std::abs(z) == 2)
          neighbours.emplace_back(0.5 * a * x, 0.5 * a * y, 0.5 * a * z);
  // k = 2 pi q / (n a), q in [0, 2n)^3: each distinct wave vector of the crystal twice (the
  // cube of side 4 pi / a holds two Brillouin zones of the FCC lattice).
  std::vector<double> values;
  for (int qx = 0; qx < 2 * n; ++qx)
    for (int qy = 0; qy < 2 * n; ++qy)
      for (int qz = 0; qz < 2 * n; ++qz) {
        const Eigen::Vector3d k = 2 * std::numbers::pi / (n * a) * Eigen::Vector3d(qx, qy, qz);
        Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
        for (const auto& r : neighbours) {
          const Eigen::Vector3d u = r.normalized();
          const Eigen::Matrix3d nn = u * u.transpose();
          d += (h.normal_stiffness * nn - h.normal_force / spacing * (Eigen::Matrix3d::Identity() - nn)) *
               (1 - std::cos(k.dot(r))) / m;
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(d);
        for (int i = 0; i < 3; ++i) values.push_back(solver.eigenvalues()[i]);
      }
  std::sort(values.begin(), values.end());
  std::vector<double> distinct;
  for (std::size_t i = 0; i < values.size(); i += 2) distinct.push_back(values[i]);
  return distinct;
}

}  // namespace

TEST_CASE("an FCC crystal's lowest modes are its closed-form dispersion", "[dem][modes]") {
  const int n = 2;
  const double spacing = 2 * modes_radius - modes_overlap;
  const Scene crystal = test::fcc(n, modes_radius, spacing);
  const std::vector<double> expected = fcc_spectrum(crystal, n, spacing);
  REQUIRE(expected.size() == 3 * crystal.particles.size());
  ModesOptions options;
  options.law = ConstraintLaw::frictionless;
  options.count = 40;
  options.solver = ModeSolver::dense;
  const ModesReport report = soft_modes(crystal, options);
  REQUIRE(report.modes.size() == 40);
  CHECK(report.negative == 0);
  CHECK(report.zero == 0);  // the three translations are left out
  const double top = expected.back();
  for (std::size_t k = 0; k < 40; ++k) CHECK(report.modes[k].eigenvalue == Approx(expected[k + 3]).margin(1e-9 * top));
  // A standing wave spreads over the whole crystal: participation ratio 2/3 for one, no less
  // than 1/4 for the mixtures a degenerate eigenspace returns; one sphere alone would be 1/32.
  for (const auto& mode : report.modes) CHECK(mode.participation_ratio > 0.25);
  // Lanczos on a degenerate spectrum: every value it returns is one of the crystal's (each pair's
  // residual is checked), but a Krylov space may miss copies of a value more multiple than its
  // block (here the block run's space stops growing on the crystal's few distinct values before
  // its pairs converge, and Spectra's single-vector Lanczos answers).
  options.solver = ModeSolver::lanczos;
  options.count = 12;
  const ModesReport lanczos = soft_modes(crystal, options);
  CHECK(lanczos.modes.front().eigenvalue == Approx(expected[3]).margin(1e-9 * top));
  for (const auto& mode : lanczos.modes) {
    const auto nearest = std::min_element(expected.begin(), expected.end(), [&](double x, double y) {
      return std::abs(x - mode.eigenvalue) < std::abs(y - mode.eigenvalue);
    });
    CHECK(mode.eigenvalue == Approx(*nearest).margin(1e-9 * top));
  }
}

TEST_CASE("a sphere on two contacts off a diameter rolls unstably, as its prestress term says", "[dem][modes]") {
  // The crystal's spheres sit 1e-4 R apart; the small sphere in an octahedral hole, moved by
  // t (1, 1, 0), presses on the +x and +y neighbours only.
  const double spacing = 2 * modes_radius * (1 - 1e-4);
  const double edge = spacing * std::sqrt(2.0);
  Scene scene = test::fcc(2, modes_radius, spacing);
  const double t = 0.1 * edge, overlap = 1e-3 * modes_radius;
  const Vec3 centre = Vec3{0.75 * edge, 0.25 * edge, 0.25 * edge} + Vec3{t, t, 0};
  const double reach = std::hypot(0.5 * edge - t, t);
  const double r = reach - modes_radius + overlap;
  scene.particles.resize(scene.particles.size() + 1);
  scene.particles.position.back() = centre;
  scene.particles.radius.back() = r;

  ModesOptions options;
  options.count = 4;
  const ModesReport report = soft_modes(scene, options);
  // Along the mechanism (theta along the chord between the outward normals m1, m2, u = arm m1 x
  // theta) the springs do no work and the prestress term takes (P/l) |u|^2 at each contact:
  // omega^2 = -2 (P/l) arm^2 (1 + c)/2 / (m arm^2 (1 + c)/2 + (2/5) m r^2), c = m1 . m2.
  const Eigen::Vector3d m1 = Eigen::Vector3d(0.5 * edge - t, -t, 0).normalized();
  const Eigen::Vector3d m2 = Eigen::Vector3d(-t, 0.5 * edge - t, 0).normalized();
  const double c = m1.dot(m2), arm = r - overlap / 2, length = reach;
  const double p = hertz(scene, modes_radius, r, overlap).normal_force;
  const double m = sphere_mass(scene, r);
  const double sin2 = (1 + c) / 2;
  const double expected = -2 * p / length * arm * arm * sin2 / (m * arm * arm * sin2 + 0.4 * m * r * r);
  REQUIRE(report.negative >= 1);
  const Mode& roller = report.modes.front();
  CHECK(roller.eigenvalue == Approx(expected).epsilon(1e-3));  // first order in P / (K_N l)
  CHECK(roller.frequency == Approx(-std::sqrt(-expected)).epsilon(1e-3));
  CHECK(roller.largest_particle == scene.particles.id.back());
  CHECK(roller.largest_particle_contacts == 2);
  CHECK(roller.largest_share > 0.99);
  CHECK(roller.participation_ratio < 2.0 / static_cast<double>(scene.particles.size()));
  CHECK(report.negative == 1);  // the crystal itself is stable
}

TEST_CASE("the dense and the Lanczos solvers give the same lowest modes of a made packing", "[dem][modes]") {
  const Scene packing = frictional_packing(60, 4);
  for (const auto law : {ConstraintLaw::frictionless, ConstraintLaw::no_slip}) {
    ModesOptions options;
    options.law = law;
    options.count = 10;
    options.solver = ModeSolver::dense;
    const ModesReport dense = soft_modes(packing, options);
    options.solver = ModeSolver::lanczos;
    const ModesReport lanczos = soft_modes(packing, options);
    INFO(to_string(law));
    CHECK(lanczos.solver.rfind("block shift-invert Lanczos (blocks of 10)", 0) == 0);
    REQUIRE(lanczos.modes.size() == dense.modes.size());
    CHECK(lanczos.negative == dense.negative);
    for (std::size_t k = 0; k < dense.modes.size(); ++k) {
      CHECK(lanczos.modes[k].eigenvalue == Approx(dense.modes[k].eigenvalue).margin(1e-9 * dense.mean_diagonal));
      if (k + 1 < dense.modes.size() &&
          std::abs(dense.modes[k + 1].eigenvalue - dense.modes[k].eigenvalue) > 1e-6 * dense.mean_diagonal)
        CHECK(lanczos.modes[k].participation_ratio == Approx(dense.modes[k].participation_ratio).epsilon(1e-5));
    }
  }
}

TEST_CASE("modes gives every mode of a small backbone, and refuses a count of 0", "[dem][modes]") {
  const Scene crystal = test::fcc(2, modes_radius, 2 * modes_radius - modes_overlap);
  ModesOptions options;
  options.law = ConstraintLaw::frictionless;
  options.count = 0;
  CHECK_THROWS_AS(soft_modes(crystal, options), InvalidArgument);
  options.count = 200;  // 96 degrees of freedom, 3 of them translations: all 93 others
  CHECK(soft_modes(crystal, options).modes.size() == 93);
  options.solver = ModeSolver::lanczos;
  CHECK_THROWS_AS(soft_modes(crystal, options), InvalidArgument);
}

TEST_CASE("the FCC crystal's density of states bins its dispersion, dense", "[dem][modes]") {
  const int n = 2;
  const double spacing = 2 * modes_radius - modes_overlap;
  const Scene crystal = test::fcc(n, modes_radius, spacing);
  const std::vector<double> expected = fcc_spectrum(crystal, n, spacing);
  DensityOfStatesOptions options;
  options.law = ConstraintLaw::frictionless;
  options.method = DensityMethod::dense;
  options.bins = 20;
  const DensityOfStates dos = density_of_states(crystal, options);
  REQUIRE(dos.omega.size() == 20);
  const double width = dos.omega_max / 20;
  CHECK(std::sqrt(expected.back()) <= dos.omega_max);  // the bound holds
  std::vector<double> want(20, 0.0);
  for (const double value : expected)
    want[std::min<std::size_t>(19, static_cast<std::size_t>(std::sqrt(std::max(value, 0.0)) / width))] +=
        1.0 / static_cast<double>(expected.size());
  for (std::size_t b = 0; b < 20; ++b) CHECK(dos.density[b] * width == Approx(want[b]).margin(1e-12));
  CHECK(dos.negative_fraction == 0.0);
}

TEST_CASE("the kernel polynomial method's density of states follows the dense one's", "[dem][modes]") {
  const Scene packing = frictional_packing(100, 5);
  DensityOfStatesOptions options;
  options.bins = 100;
  options.method = DensityMethod::dense;
  const DensityOfStates dense = density_of_states(packing, options);
  options.method = DensityMethod::kernel_polynomial;
  options.moments = 400;
  options.vectors = 64;
  const DensityOfStates kpm = density_of_states(packing, options);
  CHECK(kpm.matrix_products == 200);
  CHECK(kpm.negative_fraction == -1.0);
  // The cumulative distributions in omega agree to the stochastic trace's error (about
  // 1 / sqrt(vectors x dofs) = 0.005) and the kernel's smoothing over a bin or two.
  double cumulative_dense = 0, cumulative_kpm = 0, worst = 0;
  const double width = dense.omega_max / 100;
  for (std::size_t b = 0; b < 100; ++b) {
    cumulative_dense += dense.density[b] * width;
    cumulative_kpm += kpm.density[b] * width;
    worst = std::max(worst, std::abs(cumulative_dense - cumulative_kpm));
  }
  CHECK(worst < 0.02);
  CHECK(cumulative_dense + dense.negative_fraction == Approx(1.0).margin(1e-12));
  CHECK(cumulative_kpm == Approx(1.0).margin(0.02));
  // omega*, the boson peak: the two methods put it within a bin of each other.
  REQUIRE(std::isfinite(dense.omega_star));
  REQUIRE(std::isfinite(kpm.omega_star));
  CHECK(std::abs(kpm.omega_star - dense.omega_star) < width);
  CHECK(kpm.omega_resolution < dense.omega_resolution);
  // The expansion's lower edge is a bound on the spectrum (the lowest eigenvalue, dense) and
  // within a factor 8 of it, where Gershgorin's bound is far below.
  ModesOptions lowest_only;
  lowest_only.solver = ModeSolver::dense;
  lowest_only.count = 1;
  const double lowest = std::min(0.0, soft_modes(packing, lowest_only).modes.front().eigenvalue);
  CHECK(kpm.lower_edge <= lowest);
  CHECK(kpm.lower_edge >= 8 * lowest - 1e-6 * kpm.omega_max * kpm.omega_max);
  CHECK(kpm.factorisations >= 1);
}

TEST_CASE("with the tangential forces turning, a frictional packing's rollers are neutral, not unstable",
          "[dem][modes]") {
  // A sphere in equilibrium on two contacts carries two equal and opposite forces along the chord
  // between its contact points; rolling keeps that chord's length, so those forces do no work to
  // second order and the rolling mode has omega^2 = 0 (to the packing's unbalanced residue). The
  // prestress term alone, which turns the normal forces but not the tangential ones, makes it
  // negative.
  const Scene packing = frictional_packing(60, 4);
  ModesOptions options;
  options.count = 6;
  options.solver = ModeSolver::dense;
  const ModesReport without = soft_modes(packing, options);
  options.tangential_turning = true;
  const ModesReport with = soft_modes(packing, options);
  REQUIRE(without.negative >= 1);
  const double unstable = without.modes.front().eigenvalue;
  CHECK(std::abs(with.modes.front().eigenvalue) < 1e-2 * std::abs(unstable));
  // The stable modes above move by the turning's small order only.
  const Mode& top_without = without.modes.back();
  const Mode& top_with = with.modes.back();
  if (top_without.eigenvalue > 0) CHECK(top_with.eigenvalue == Approx(top_without.eigenvalue).epsilon(0.05));
  // The density of states takes the turning too: its expansion's lower edge, a bound within a
  // factor 8 of the lowest eigenvalue or as close to 0 as the kernel's width asks (so many
  // moments here), follows that eigenvalue up towards 0.
  DensityOfStatesOptions density;
  density.method = DensityMethod::kernel_polynomial;
  density.moments = 4000;
  const double edge_without = density_of_states(packing, density).lower_edge;
  density.tangential_turning = true;
  const double edge_with = density_of_states(packing, density).lower_edge;
  CHECK(edge_without <= unstable);
  CHECK(edge_with <= std::min(0.0, with.modes.front().eigenvalue));
  CHECK(edge_with > 0.1 * edge_without);
}
