#include "granmod/dem/linear_response.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>

#include "granmod/dem/measure.hpp"
#include "granmod/theory/errors.hpp"

namespace granmod::dem {
namespace {

using Block = std::array<std::array<double, 3>, 3>;

Block zero_block() { return {{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}}; }
Block identity_block(double s) {
  Block b = zero_block();
  for (int k = 0; k < 3; ++k) b[k][k] = s;
  return b;
}
// N theta = s (n x theta).
Block cross_block(const Vec3& n, double s) {
  return {{{0, -s * n.z, s * n.y}, {s * n.z, 0, -s * n.x}, {-s * n.y, s * n.x, 0}}};
}
Block multiply(const Block& a, const Block& b) {
  Block c = zero_block();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      for (int s = 0; s < 3; ++s) c[r][k] += a[r][s] * b[s][k];
  return c;
}
Block transpose(const Block& a) {
  Block t = zero_block();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t[r][c] = a[c][r];
  return t;
}
Vec3 block_times(const Block& a, const Vec3& v) {
  return {a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z, a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z,
          a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z};
}

// One contact between non-rattlers, linearised (see the header for what is kept).
struct LinearContact {
  std::uint32_t i, j;
  Vec3 branch, normal, force;
  double arm_i, arm_j;
  Block contact_stiffness;  // S = K_N nn + K_T (I - nn), on the contact-point displacement
  Block prestress;          // (P / l) (I - nn), on the centre displacement
  // B (contact points) and C (centres) blocks for u_i, theta_i, u_j, theta_j.
  std::array<Block, 4> b, c;
};

template <class Model>
LinearResponse solve(const Scene& scene, const LinearResponseOptions& options) {
  const Engine<Model> engine(scene, {});
  const Measurement m = measure(engine);
  const auto& rattler = m.coordination.is_rattler;
  const std::size_t n = engine.particles().size();
  const auto& radius = engine.particles().radius;
  const auto pair = theory::identical_spheres(engine.scene().material.elastic);

  // Degrees of freedom of the backbone; the first backbone particle's translations are held to
  // remove the three rigid translations of the periodic packing.
  std::vector<std::int64_t> translation_dof(n, -1), rotation_dof(n, -1);
  std::int64_t count = 0;
  std::int64_t held = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (rattler[i]) continue;
    if (held < 0) {
      held = static_cast<std::int64_t>(i);
    } else {
      translation_dof[i] = count;
      count += 3;
    }
    if (Model::tangential) {
      rotation_dof[i] = count;
      count += 3;
    }
  }
  if (held < 0) throw InvalidArgument("linear response: every particle is a rattler");
  auto dof = [&](std::uint32_t particle, int block, int k) -> std::int64_t {
    const std::int64_t base = block == 0 ? translation_dof[particle] : rotation_dof[particle];
    return base < 0 ? -1 : base + k;
  };

  std::vector<LinearContact> contacts;
  for (const auto& record : engine.contacts()) {
    if (rattler[record.first] || rattler[record.second]) continue;
    LinearContact c{};
    c.i = record.first;
    c.j = record.second;
    c.branch = record.branch;
    const double length = norm(record.branch);
    c.normal = (1.0 / length) * record.branch;
    c.force = record.force;
    c.arm_i = radius[c.i] - 0.5 * record.overlap;
    c.arm_j = radius[c.j] - 0.5 * record.overlap;
    auto p = pair;
    p.effective_radius = radius[c.i] * radius[c.j] / (radius[c.i] + radius[c.j]);
    const double kn = theory::normal_stiffness(p, record.overlap);
    const double kt = Model::tangential ? theory::tangential_stiffness(p, record.overlap) : 0.0;
    const Block nn = [&] {
      Block o = zero_block();
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) o[r][s] = c.normal[r] * c.normal[s];
      return o;
    }();
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) {
        const double perpendicular = (r == s ? 1.0 : 0.0) - nn[r][s];
        c.contact_stiffness[r][s] = kn * nn[r][s] + kt * perpendicular;
        c.prestress[r][s] = record.normal_force / length * perpendicular;
      }
    c.b = {identity_block(-1), cross_block(c.normal, c.arm_i), identity_block(1), cross_block(c.normal, c.arm_j)};
    c.c = {identity_block(-1), zero_block(), identity_block(1), zero_block()};
    contacts.push_back(c);
  }
  if (contacts.empty()) throw InvalidArgument("linear response: no contacts between non-rattlers");

  // K = sum B^T S B - C^T (P/l)(I - nn) C over the contacts.
  std::vector<Eigen::Triplet<double>> triplets;
  auto block_particle = [](const LinearContact& c, int a) { return a < 2 ? c.i : c.j; };
  auto block_kind = [](int a) { return a % 2; };
  for (const auto& c : contacts) {
    for (int a = 0; a < 4; ++a) {
      if (!Model::tangential && a % 2 == 1) continue;
      for (int bb = 0; bb < 4; ++bb) {
        if (!Model::tangential && bb % 2 == 1) continue;
        Block k = multiply(transpose(c.b[a]), multiply(c.contact_stiffness, c.b[bb]));
        const Block g = multiply(transpose(c.c[a]), multiply(c.prestress, c.c[bb]));
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s) {
            const std::int64_t row = dof(block_particle(c, a), block_kind(a), r);
            const std::int64_t col = dof(block_particle(c, bb), block_kind(bb), s);
            if (row < 0 || col < 0) continue;
            const double value = k[r][s] - g[r][s];
            if (value != 0.0) triplets.emplace_back(static_cast<int>(row), static_cast<int>(col), value);
          }
      }
    }
  }
  Eigen::SparseMatrix<double> stiffness(static_cast<int>(count), static_cast<int>(count));
  stiffness.setFromTriplets(triplets.begin(), triplets.end());
  // Sparse LDL^T: the matrix is symmetric; near isostaticity it is singular or indefinite, which
  // LDL^T (unlike LL^T) factorises and shows in its pivots.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(stiffness);
  if (solver.info() != Eigen::Success) throw InvalidArgument("linear response: the stiffness matrix could not be factorised");
  const Eigen::VectorXd pivots = solver.vectorD();
  const double largest = pivots.cwiseAbs().maxCoeff();
  LinearResponse result{};
  for (Eigen::Index k = 0; k < pivots.size(); ++k) {
    if (pivots[k] <= options.floppy_pivot * largest) ++result.floppy_modes;
  }
  const double smallest = pivots.cwiseAbs().minCoeff();
  result.condition_estimate = smallest > 0 ? largest / smallest : INFINITY;

  const double volume = engine.scene().cell.volume();
  const Mat3 sigma = m.contact_stress;
  for (int mode = 0; mode < 6; ++mode) {
    // Unit compression-positive strain in Voigt order with engineering shears; grad = -eps.
    Mat3 eps;
    if (mode < 3) eps.m[mode][mode] = 1.0;
    const int pairs[3][2] = {{1, 2}, {0, 2}, {0, 1}};
    if (mode >= 3) eps.m[pairs[mode - 3][0]][pairs[mode - 3][1]] = eps.m[pairs[mode - 3][1]][pairs[mode - 3][0]] = 0.5;
    const Mat3 grad = -1.0 * eps;
    Eigen::VectorXd load = Eigen::VectorXd::Zero(count);
    for (const auto& c : contacts) {
      const Vec3 g = grad * c.branch;
      const Vec3 elastic = block_times(c.contact_stiffness, g);
      const Vec3 turning = block_times(c.prestress, g);
      for (int a = 0; a < 4; ++a) {
        if (!Model::tangential && a % 2 == 1) continue;
        // f_aff = -B^T S g + C^T (P/l)(I - nn) g
        const Vec3 value = -1.0 * block_times(transpose(c.b[a]), elastic) + block_times(transpose(c.c[a]), turning);
        for (int r = 0; r < 3; ++r) {
          const std::int64_t row = dof(block_particle(c, a), block_kind(a), r);
          if (row >= 0) load[row] += value[r];
        }
      }
    }
    const Eigen::VectorXd q = solver.solve(load);
    Mat3 change;
    for (const auto& c : contacts) {
      auto displacement = [&](int a) {
        const std::int64_t base = dof(block_particle(c, a), block_kind(a), 0);
        if (base < 0) return Vec3{};
        return Vec3{q[base], q[base + 1], q[base + 2]};
      };
      Vec3 contact_points = grad * c.branch, centres = grad * c.branch;
      for (int a = 0; a < 4; ++a) {
        if (!Model::tangential && a % 2 == 1) continue;
        const Vec3 u = displacement(a);
        contact_points += block_times(c.b[a], u);
        centres += block_times(c.c[a], u);
      }
      const Vec3 force_change = -1.0 * block_times(c.contact_stiffness, contact_points) + block_times(c.prestress, centres);
      change = change + outer(force_change, c.branch) + outer(c.force, centres);
    }
    change = (1.0 / volume) * change + (-grad.trace()) * sigma;
    const double voigt[6] = {change.m[0][0], change.m[1][1], change.m[2][2], 0.5 * (change.m[1][2] + change.m[2][1]),
                             0.5 * (change.m[0][2] + change.m[2][0]), 0.5 * (change.m[0][1] + change.m[1][0])};
    for (int a = 0; a < 6; ++a) result.stiffness[a][mode] = voigt[a];
  }
  const auto& C = result.stiffness;
  result.bulk = (C[0][0] + C[1][1] + C[2][2] + 2 * (C[0][1] + C[0][2] + C[1][2])) / 9;
  result.shear = (C[0][0] + C[1][1] + C[2][2] - C[0][1] - C[0][2] - C[1][2] + 3 * (C[3][3] + C[4][4] + C[5][5])) / 15;
  result.shear_12 = C[5][5];
  result.degrees_of_freedom = static_cast<std::size_t>(count);
  result.contacts_used = contacts.size();
  result.rattlers = m.coordination.rattlers;
  result.solver = "Eigen SimplicialLDLT (sparse LDL^T)";
  return result;
}

}  // namespace

LinearResponse linear_response(const Scene& scene, const LinearResponseOptions& options) {
  if (options.rotations) return solve<HertzMindlinNoSlip>(scene, options);
  return solve<FrictionlessHertz>(scene, options);
}

}  // namespace granmod::dem
