#include "linear_network.hpp"

#include <algorithm>
#include <cmath>

#include "granmod/base/errors.hpp"
#include "granmod/dem/measure.hpp"

namespace granmod::dem {

ElasticTensor ElasticTensor::from_stiffness(const std::array<std::array<double, 6>, 6>& c) {
  ElasticTensor t{};
  t.stiffness = c;
  t.bulk = (c[0][0] + c[1][1] + c[2][2] + 2 * (c[0][1] + c[0][2] + c[1][2])) / 9;
  t.shear = (c[0][0] + c[1][1] + c[2][2] - c[0][1] - c[0][2] - c[1][2] + 3 * (c[3][3] + c[4][4] + c[5][5])) / 15;
  t.shear_12 = c[5][5];
  return t;
}

namespace detail {

LinearContact linear_contact(const ContactRecord& record, const theory::HertzMindlinPair<double>& pair, double radius_i,
                             double radius_j, bool tangential, bool turning) {
  LinearContact c{};
  c.i = record.first;
  c.j = record.second;
  c.branch = eigen(record.branch);
  c.force = eigen(record.force);
  const double length = c.branch.norm();
  const Vector3 normal = c.branch / length;
  const double kn = theory::normal_stiffness(pair, record.overlap);
  const double kt = tangential ? theory::tangential_stiffness(pair, record.overlap) : 0.0;
  const Matrix3 nn = normal * normal.transpose();
  const Matrix3 perpendicular = Matrix3::Identity() - nn;
  c.stiffness = kn * nn + kt * perpendicular;
  c.prestress = record.normal_force / length * perpendicular;
  const double arm_i = radius_i - 0.5 * record.overlap, arm_j = radius_j - 0.5 * record.overlap;
  c.b = {Matrix3(-Matrix3::Identity()), cross_matrix(normal, arm_i), Matrix3::Identity(), cross_matrix(normal, arm_j)};
  if (tangential && turning) {
    const Vector3 t = perpendicular * c.force;  // the tangential force on j
    const Matrix3 force_turn = -(normal * t.transpose()) / length;
    const Vector3 lever_torque = -normal.cross(t);  // per unit lever
    auto torque_turn = [&](double arm) {
      return Matrix3(0.5 * lever_torque * normal.transpose() + arm / length * cross_matrix(t, 1.0) * perpendicular);
    };
    c.turning = {Matrix3(-force_turn), torque_turn(arm_i), force_turn, torque_turn(arm_j)};
  }
  return c;
}

template <class Model>
Network linearise(const Scene& scene, bool turning) {
  const Engine<Model> engine(scene, {});
  const Measurement m = measure(engine);
  Network network;
  network.rattler = m.coordination.is_rattler;
  network.rattlers = m.coordination.rattlers;
  network.rotations = Model::tangential;
  network.turning = Model::tangential && turning;
  network.volume = engine.scene().cell.volume();
  for (int r = 0; r < 3; ++r)
    for (int s = 0; s < 3; ++s) network.stress(r, s) = m.contact_stress.m[r][s];
  const auto& radius = engine.particles().radius;
  network.radius = radius;
  network.id = engine.particles().id;
  const auto pair = theory::identical_spheres(engine.scene().material.elastic);
  const auto records = contacts(engine);
  // Reserved: growing a vector of 768-byte contacts copies each about twice (50 of this loop's
  // 106 ms on 10,000 spheres).
  network.contacts.reserve(records.size());
  for (const auto& record : records) {
    if (network.rattler[record.first] || network.rattler[record.second]) continue;
    const double ri = radius[record.first], rj = radius[record.second];
    network.contacts.push_back(
        linear_contact(record, theory::with_radii(pair, ri, rj), ri, rj, Model::tangential, network.turning));
  }
  if (network.contacts.empty()) throw InvalidArgument("linear response: no contacts between non-rattlers");
  return network;
}

Network linearise(const Scene& scene, bool rotations, bool turning) {
  return rotations ? linearise<HertzMindlinNoSlip>(scene, turning) : linearise<FrictionlessHertz>(scene, false);
}

ElasticTensor tensor_from_displacements(const Network& network, const ParticleDisplacement& displacement,
                                        const Matrix6& residual_work) {
  std::array<std::array<double, 6>, 6> c{};
  for (std::size_t mode = 0; mode < 6; ++mode) {
    const Matrix3& grad = network.grads[mode];
    Matrix3 sum = Matrix3::Zero();
    for (const auto& contact : network.contacts)
      sum += contact.stress_change(grad, displacement(contact.i, mode), displacement(contact.j, mode));
    const auto column = network.voigt_column(sum, grad);
    for (std::size_t b = 0; b < 6; ++b)
      c[b][mode] =
          column[b] - residual_work(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(mode)) / network.volume;
  }
  return ElasticTensor::from_stiffness(c);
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

}  // namespace detail

ElasticTensor network_approximation(const Scene& scene, NetworkApproximation approximation, bool rotations) {
  const detail::Network network = detail::linearise(scene, rotations);
  switch (approximation) {
    case NetworkApproximation::affine:
      return detail::affine(network);
    case NetworkApproximation::local_particle:
      return detail::local_particle(network);
    case NetworkApproximation::local_pair:
      return detail::local_pair(network);
  }
  throw InvalidArgument("network approximation: unknown kind");
}

}  // namespace granmod::dem
