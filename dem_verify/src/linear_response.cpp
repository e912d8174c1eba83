#include "granmod/dem/linear_response.hpp"

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "granmod/dem/measure.hpp"
#include "granmod/dem/voigt.hpp"
#include "granmod/theory/errors.hpp"

namespace granmod::dem {

ElasticTensor ElasticTensor::from_stiffness(const std::array<std::array<double, 6>, 6>& c) {
  ElasticTensor t{};
  t.stiffness = c;
  t.bulk = (c[0][0] + c[1][1] + c[2][2] + 2 * (c[0][1] + c[0][2] + c[1][2])) / 9;
  t.shear = (c[0][0] + c[1][1] + c[2][2] - c[0][1] - c[0][2] - c[1][2] + 3 * (c[3][3] + c[4][4] + c[5][5])) / 15;
  t.shear_12 = c[5][5];
  return t;
}

namespace {

using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

Vector3 eigen(const Vec3& v) { return {v.x, v.y, v.z}; }

// N theta = s (n x theta).
Matrix3 cross_matrix(const Vector3& n, double s) {
  Matrix3 m;
  m << 0, -s * n.z(), s * n.y(), s * n.z(), 0, -s * n.x(), -s * n.y(), s * n.x(), 0;
  return m;
}

// One contact between non-rattlers, linearised (see the header for what is kept). Its four
// blocks act on (u_i, theta_i, u_j, theta_j): B maps them to the relative displacement of the
// contact points, C = (-I, 0, I, 0) to that of the centres.
struct LinearContact {
  std::uint32_t i, j;
  Vector3 branch, force;
  Matrix3 stiffness;  // S = K_N nn + K_T (I - nn), on the contact-point displacement
  Matrix3 prestress;  // G = (P / l) (I - nn), on the centre displacement
  std::array<Matrix3, 4> b;

  Matrix3 c(int block) const {
    if (block % 2 == 1) return Matrix3::Zero();
    return block == 0 ? Matrix3(-Matrix3::Identity()) : Matrix3(Matrix3::Identity());
  }
  // The 3x3 block of this contact's stiffness K_ab = B_a^T S B_b - C_a^T G C_b.
  Matrix3 block(int a, int b_) const {
    return b[a].transpose() * stiffness * b[b_] - c(a).transpose() * prestress * c(b_);
  }
  // The force on block a when every contact follows the displacement gradient `grad`:
  // f_a = -B_a^T S g + C_a^T G g, g = grad l.
  Vector3 affine_load(int a, const Matrix3& grad) const {
    const Vector3 g = grad * branch;
    return -(b[a].transpose() * (stiffness * g)) + c(a).transpose() * (prestress * g);
  }
  // This contact's part of V dsigma for the fluctuations q_i, q_j (6 each) on top of `grad`:
  // the force change times the branch vector plus the force times the branch vector's change.
  Matrix3 stress_change(const Matrix3& grad, const Vector6& qi, const Vector6& qj) const {
    const Vector3 g = grad * branch;
    const Vector3 points = g + b[0] * qi.head<3>() + b[1] * qi.tail<3>() + b[2] * qj.head<3>() + b[3] * qj.tail<3>();
    const Vector3 centres = g - qi.head<3>() + qj.head<3>();
    const Vector3 force_change = -(stiffness * points) + prestress * centres;
    return force_change * branch.transpose() + force * centres.transpose();
  }
};

// The six unit compression-positive strains in Voigt order with engineering shears, as
// displacement gradients (grad = -eps).
std::array<Matrix3, 6> unit_gradients() {
  std::array<Matrix3, 6> grads;
  for (int mode = 0; mode < 6; ++mode) {
    const Mat3 eps = voigt_unit_strain(mode);
    Matrix3& grad = grads[static_cast<std::size_t>(mode)];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) grad(r, c) = -eps.m[r][c];
  }
  return grads;
}

// The linearised network of a packing: its backbone contacts and the per-particle blocks that
// the local rungs need.
struct Network {
  std::vector<LinearContact> contacts;
  std::vector<bool> rattler;
  std::size_t rattlers = 0;
  bool rotations = true;
  double volume = 0.0;
  Matrix3 stress;  // contact stress of the state, Pa
  std::array<Matrix3, 6> grads = unit_gradients();

  std::size_t particles() const { return rattler.size(); }

  // Per-particle diagonal blocks K_ii (6x6). Without rotations the rotation block is the
  // identity with no load: it decouples and stays at zero.
  std::vector<Matrix6> diagonal_blocks() const {
    std::vector<Matrix6> blocks(particles(), Matrix6::Zero());
    for (const auto& c : contacts) {
      for (int side = 0; side < 2; ++side) {
        Matrix6& k = blocks[side == 0 ? c.i : c.j];
        const int first = 2 * side;
        k.block<3, 3>(0, 0) += c.block(first, first);
        if (rotations) {
          k.block<3, 3>(0, 3) += c.block(first, first + 1);
          k.block<3, 3>(3, 0) += c.block(first + 1, first);
          k.block<3, 3>(3, 3) += c.block(first + 1, first + 1);
        }
      }
    }
    if (!rotations)
      for (auto& k : blocks) k.block<3, 3>(3, 3) = Matrix3::Identity();
    return blocks;
  }
  // Per-particle affine loads for one strain mode (6 each).
  std::vector<Vector6> loads(const Matrix3& grad) const {
    std::vector<Vector6> f(particles(), Vector6::Zero());
    for (const auto& c : contacts) {
      f[c.i].head<3>() += c.affine_load(0, grad);
      f[c.j].head<3>() += c.affine_load(2, grad);
      if (rotations) {
        f[c.i].tail<3>() += c.affine_load(1, grad);
        f[c.j].tail<3>() += c.affine_load(3, grad);
      }
    }
    return f;
  }
  // The 6x6 off-diagonal block K_ij of contact c (6 x 6 on (u_i, theta_i) x (u_j, theta_j)).
  Matrix6 coupling_block(const LinearContact& c) const {
    Matrix6 k = Matrix6::Zero();
    k.block<3, 3>(0, 0) = c.block(0, 2);
    if (rotations) {
      k.block<3, 3>(0, 3) = c.block(0, 3);
      k.block<3, 3>(3, 0) = c.block(1, 2);
      k.block<3, 3>(3, 3) = c.block(1, 3);
    }
    return k;
  }
  // One Voigt column of the tensor from V dsigma summed over the contacts.
  std::array<double, 6> voigt_column(const Matrix3& sum, const Matrix3& grad) const {
    const Matrix3 change = sum / volume - grad.trace() * stress;
    Mat3 m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m.m[r][c] = change(r, c);
    return voigt_components(m);
  }
};

template <class Model>
Network linearise(const Scene& scene) {
  const Engine<Model> engine(scene, {});
  const Measurement m = measure(engine);
  Network network;
  network.rattler = m.coordination.is_rattler;
  network.rattlers = m.coordination.rattlers;
  network.rotations = Model::tangential;
  network.volume = engine.scene().cell.volume();
  for (int r = 0; r < 3; ++r)
    for (int s = 0; s < 3; ++s) network.stress(r, s) = m.contact_stress.m[r][s];
  const auto& radius = engine.particles().radius;
  const auto pair = theory::identical_spheres(engine.scene().material.elastic);
  for (const auto& record : engine.contacts()) {
    if (network.rattler[record.first] || network.rattler[record.second]) continue;
    LinearContact c{};
    c.i = record.first;
    c.j = record.second;
    c.branch = eigen(record.branch);
    c.force = eigen(record.force);
    const double length = c.branch.norm();
    const Vector3 normal = c.branch / length;
    const auto p = theory::with_radii(pair, radius[c.i], radius[c.j]);
    const double kn = theory::normal_stiffness(p, record.overlap);
    const double kt = Model::tangential ? theory::tangential_stiffness(p, record.overlap) : 0.0;
    const Matrix3 nn = normal * normal.transpose();
    const Matrix3 perpendicular = Matrix3::Identity() - nn;
    c.stiffness = kn * nn + kt * perpendicular;
    c.prestress = record.normal_force / length * perpendicular;
    const double arm_i = radius[c.i] - 0.5 * record.overlap, arm_j = radius[c.j] - 0.5 * record.overlap;
    c.b = {Matrix3(-Matrix3::Identity()), cross_matrix(normal, arm_i), Matrix3::Identity(), cross_matrix(normal, arm_j)};
    network.contacts.push_back(c);
  }
  if (network.contacts.empty()) throw InvalidArgument("linear response: no contacts between non-rattlers");
  return network;
}

Network linearise(const Scene& scene, bool rotations) {
  return rotations ? linearise<HertzMindlinNoSlip>(scene) : linearise<FrictionlessHertz>(scene);
}

// Solves a small symmetric block exactly where it is stiff: a pseudo-inverse that leaves a
// floppy direction (a particle spinning about its only contact axis, say) at zero.
template <int Size>
Eigen::Matrix<double, Size, 1> local_solve(const Eigen::Matrix<double, Size, Size>& k,
                                           const Eigen::Matrix<double, Size, 1>& f) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, Size, Size>> eigen(0.5 * (k + k.transpose()));
  const auto& values = eigen.eigenvalues();
  const double cutoff = 1e-12 * values.cwiseAbs().maxCoeff();
  Eigen::Matrix<double, Size, 1> projected = eigen.eigenvectors().transpose() * f;
  for (int a = 0; a < Size; ++a) projected[a] = std::abs(values[a]) > cutoff ? projected[a] / values[a] : 0.0;
  return eigen.eigenvectors() * projected;
}

ElasticTensor local_particle(const Network& network) {
  const auto blocks = network.diagonal_blocks();
  std::array<std::array<double, 6>, 6> c{};
  for (std::size_t mode = 0; mode < 6; ++mode) {
    const Matrix3& grad = network.grads[mode];
    const auto f = network.loads(grad);
    std::vector<Vector6> q(network.particles(), Vector6::Zero());
    for (std::size_t i = 0; i < q.size(); ++i)
      if (!network.rattler[i]) q[i] = local_solve<6>(blocks[i], f[i]);
    Matrix3 sum = Matrix3::Zero();
    for (const auto& contact : network.contacts) sum += contact.stress_change(grad, q[contact.i], q[contact.j]);
    const auto column = network.voigt_column(sum, grad);
    for (std::size_t a = 0; a < 6; ++a) c[a][mode] = column[a];
  }
  return ElasticTensor::from_stiffness(c);
}

// Each contact's force change from its own pair (i, j) relaxed with every other particle
// following the strain: a 12x12 solve per contact. A second contact between the same two
// particles (through another periodic image, in a tiny cell) counts as a neighbour.
ElasticTensor local_pair(const Network& network) {
  using Matrix12 = Eigen::Matrix<double, 12, 12>;
  using Vector12 = Eigen::Matrix<double, 12, 1>;
  const auto blocks = network.diagonal_blocks();
  std::array<std::vector<Vector6>, 6> loads;
  for (std::size_t mode = 0; mode < 6; ++mode) loads[mode] = network.loads(network.grads[mode]);
  std::array<Matrix3, 6> sums;
  sums.fill(Matrix3::Zero());
  for (const auto& contact : network.contacts) {
    Matrix12 k;
    const Matrix6 coupling = network.coupling_block(contact);
    k << blocks[contact.i], coupling, coupling.transpose(), blocks[contact.j];
    for (std::size_t mode = 0; mode < 6; ++mode) {
      Vector12 f;
      f << loads[mode][contact.i], loads[mode][contact.j];
      const Vector12 q = local_solve<12>(k, f);
      sums[mode] += contact.stress_change(network.grads[mode], q.head<6>(), q.tail<6>());
    }
  }
  std::array<std::array<double, 6>, 6> c{};
  for (std::size_t mode = 0; mode < 6; ++mode) {
    const auto column = network.voigt_column(sums[mode], network.grads[mode]);
    for (std::size_t a = 0; a < 6; ++a) c[a][mode] = column[a];
  }
  return ElasticTensor::from_stiffness(c);
}

ElasticTensor affine(const Network& network) {
  std::array<std::array<double, 6>, 6> c{};
  for (std::size_t mode = 0; mode < 6; ++mode) {
    Matrix3 sum = Matrix3::Zero();
    for (const auto& contact : network.contacts)
      sum += contact.stress_change(network.grads[mode], Vector6::Zero(), Vector6::Zero());
    const auto column = network.voigt_column(sum, network.grads[mode]);
    for (std::size_t a = 0; a < 6; ++a) c[a][mode] = column[a];
  }
  return ElasticTensor::from_stiffness(c);
}

// Global degrees of freedom: 3 or 6 per backbone particle; the first backbone particle's
// translations are held to remove the three rigid translations of the periodic packing.
struct DofMap {
  std::vector<std::int64_t> first;  // per particle: index of u_x, or -1 for a rattler
  std::int64_t held = -1;
  std::int64_t count = 0;
  int per_particle = 6;

  // Global index of component k (0..5) of a particle, or -1 when not a degree of freedom.
  std::int64_t index(std::uint32_t particle, int k) const {
    if (first[particle] < 0 || k >= per_particle) return -1;
    if (static_cast<std::int64_t>(particle) == held) return k < 3 ? -1 : first[particle] + k - 3;
    return first[particle] + k;
  }
};

DofMap dof_map(const Network& network) {
  DofMap map;
  map.per_particle = network.rotations ? 6 : 3;
  map.first.assign(network.particles(), -1);
  for (std::size_t i = 0; i < network.particles(); ++i) {
    if (network.rattler[i]) continue;
    map.first[i] = map.count;
    if (map.held < 0) {
      map.held = static_cast<std::int64_t>(i);
      map.count += map.per_particle - 3;
    } else {
      map.count += map.per_particle;
    }
  }
  if (map.held < 0) throw InvalidArgument("linear response: every particle is a rattler");
  return map;
}

template <int Options>
Eigen::SparseMatrix<double, Options> assemble(const Network& network, const DofMap& map) {
  std::vector<Eigen::Triplet<double>> triplets;
  const int blocks = network.rotations ? 4 : 2;
  for (const auto& c : network.contacts) {
    for (int ai = 0; ai < blocks; ++ai) {
      // Block order (u_i, theta_i, u_j, theta_j); without rotations only u_i, u_j.
      const int a = network.rotations ? ai : 2 * ai;
      for (int bi = 0; bi < blocks; ++bi) {
        const int b = network.rotations ? bi : 2 * bi;
        const Matrix3 k = c.block(a, b);
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s) {
            const std::int64_t row = map.index(a < 2 ? c.i : c.j, 3 * (a % 2) + r);
            const std::int64_t col = map.index(b < 2 ? c.i : c.j, 3 * (b % 2) + s);
            if (row >= 0 && col >= 0 && k(r, s) != 0.0) triplets.emplace_back(static_cast<int>(row), static_cast<int>(col), k(r, s));
          }
      }
    }
  }
  Eigen::SparseMatrix<double, Options> k(static_cast<int>(map.count), static_cast<int>(map.count));
  k.setFromTriplets(triplets.begin(), triplets.end());
  return k;
}

Eigen::VectorXd global_load(const Network& network, const DofMap& map, const Matrix3& grad) {
  const auto f = network.loads(grad);
  Eigen::VectorXd load = Eigen::VectorXd::Zero(map.count);
  for (std::uint32_t i = 0; i < f.size(); ++i)
    for (int k = 0; k < 6; ++k) {
      const std::int64_t row = map.index(i, k);
      if (row >= 0) load[row] = f[i][k];
    }
  return load;
}

Matrix3 stress_sum(const Network& network, const DofMap& map, const Matrix3& grad, const Eigen::VectorXd& q) {
  auto particle = [&](std::uint32_t i) {
    Vector6 v = Vector6::Zero();
    for (int k = 0; k < 6; ++k) {
      const std::int64_t index = map.index(i, k);
      if (index >= 0) v[k] = q[index];
    }
    return v;
  };
  Matrix3 sum = Matrix3::Zero();
  for (const auto& c : network.contacts) sum += c.stress_change(grad, particle(c.i), particle(c.j));
  return sum;
}

}  // namespace

LinearResponse linear_response(const Scene& scene, const LinearResponseOptions& options) {
  const Network network = linearise(scene, options.rotations);
  const DofMap map = dof_map(network);
  LinearResponse result{};
  result.degrees_of_freedom = static_cast<std::size_t>(map.count);
  result.contacts_used = network.contacts.size();
  result.rattlers = network.rattlers;
  const bool direct = options.solver == LinearSolver::ldlt ||
                      (options.solver == LinearSolver::automatic && result.degrees_of_freedom <= options.direct_limit);
  std::array<Eigen::VectorXd, 6> solutions;
  if (direct) {
    // Sparse LDL^T: the matrix is symmetric; near isostaticity it is singular or indefinite,
    // which LDL^T (unlike LL^T) factorises and shows in its pivots.
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(assemble<Eigen::ColMajor>(network, map));
    if (solver.info() != Eigen::Success) throw InvalidArgument("linear response: the stiffness matrix could not be factorised");
    const Eigen::VectorXd pivots = solver.vectorD();
    const double largest = pivots.cwiseAbs().maxCoeff();
    std::size_t floppy = 0;
    for (Eigen::Index k = 0; k < pivots.size(); ++k)
      if (pivots[k] <= options.floppy_pivot * largest) ++floppy;
    const double smallest = pivots.cwiseAbs().minCoeff();
    result.floppy_modes = floppy;
    result.condition_estimate = smallest > 0 ? largest / smallest : INFINITY;
    for (std::size_t mode = 0; mode < 6; ++mode) solutions[mode] = solver.solve(global_load(network, map, network.grads[mode]));
    result.solver = "Eigen SimplicialLDLT (sparse LDL^T, AMD ordering)";
  } else {
    // Conjugate gradients need only a consistent right-hand side, which the affine load is
    // (a floppy mode moves no contact, so it does no work against the load); a row-major matrix
    // lets Eigen spread the mat-vec over the OpenMP threads, row by row, so the result does not
    // depend on their number.
    const Eigen::SparseMatrix<double, Eigen::RowMajor> k = assemble<Eigen::RowMajor>(network, map);
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double, Eigen::RowMajor>, Eigen::Lower | Eigen::Upper> solver(k);
    solver.setTolerance(options.cg_tolerance);
    solver.setMaxIterations(static_cast<Eigen::Index>(options.cg_max_iterations));
    std::size_t iterations = 0;
    double residual = 0.0;
    for (std::size_t mode = 0; mode < 6; ++mode) {
      solutions[mode] = solver.solve(global_load(network, map, network.grads[mode]));
      iterations = std::max(iterations, static_cast<std::size_t>(solver.iterations()));
      residual = std::max(residual, solver.error());
      if (solver.info() != Eigen::Success) {
        throw InvalidArgument("linear response: conjugate gradients stopped at relative residual " +
                              format_number(solver.error()) + " after " + std::to_string(solver.iterations()) +
                              " iterations; the network is close to floppy: use the LDL^T solver to count floppy modes");
      }
    }
    result.iterations = iterations;
    result.residual = residual;
    result.solver = "Eigen ConjugateGradient (Jacobi preconditioner)";
  }
  std::array<std::array<double, 6>, 6> c{};
  for (std::size_t mode = 0; mode < 6; ++mode) {
    const auto column = network.voigt_column(stress_sum(network, map, network.grads[mode], solutions[mode]), network.grads[mode]);
    for (std::size_t a = 0; a < 6; ++a) c[a][mode] = column[a];
  }
  result.elastic = ElasticTensor::from_stiffness(c);
  return result;
}

ElasticTensor network_approximation(const Scene& scene, NetworkApproximation approximation, bool rotations) {
  const Network network = linearise(scene, rotations);
  switch (approximation) {
    case NetworkApproximation::affine: return affine(network);
    case NetworkApproximation::local_particle: return local_particle(network);
    case NetworkApproximation::local_pair: return local_pair(network);
  }
  throw InvalidArgument("network approximation: unknown kind");
}

}  // namespace granmod::dem
