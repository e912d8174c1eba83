#pragma once
// The linearised contact network of a packing (linear_response.hpp): its backbone contacts, the
// per-particle blocks and loads, and the network rungs that need no global solve. Private to
// the library: linear_network.cpp builds it, linear_response.cpp solves on it.
#include <Eigen/Dense>
#include <array>
#include <functional>
#include <vector>

#include "granmod/dem/contact_record.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/voigt.hpp"
#include "granmod/theory/hertz_mindlin.hpp"

namespace granmod::dem::detail {

using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

inline Vector3 eigen(const Vec3& v) { return {v.x, v.y, v.z}; }

// N theta = s (n x theta).
inline Matrix3 cross_matrix(const Vector3& n, double s) {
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
  // The tangential force T turning with the contact (SPEC 10's completion; zero unless asked
  // for): R_a is block a's generalised force per centre displacement dl. The DEM projects its
  // spring into the turned tangent plane, dT = -n (T.dn) with dn = (I - nn) dl / l, so the force
  // on j gains R_2 = -n T^T / l (R_0 = -R_2); each sphere's torque a (-n x T) gains
  // R_1, R_3 = (-n x T) n^T / 2 + (a / l) [T]x (I - nn), its lever a = R - delta/2 and the turned
  // normal. Not a gradient (the spring has a history), so these blocks are not symmetric.
  std::array<Matrix3, 4> turning{Matrix3::Zero(), Matrix3::Zero(), Matrix3::Zero(), Matrix3::Zero()};

  Matrix3 c(int block) const {
    if (block % 2 == 1) return Matrix3::Zero();
    return block == 0 ? Matrix3(-Matrix3::Identity()) : Matrix3(Matrix3::Identity());
  }
  // The 3x3 blocks of this contact's stiffness K_ab = B_a^T S B_b - C_a^T G C_b - R_a C_b: the
  // springs' part and the prestress part (both positive semi-definite), the tangential force's
  // turning, and K itself.
  Matrix3 spring_block(int a, int b_) const { return b[a].transpose() * stiffness * b[b_]; }
  Matrix3 prestress_block(int a, int b_) const { return c(a).transpose() * prestress * c(b_); }
  Matrix3 turning_block(int a, int b_) const { return -(turning[a] * c(b_)); }
  Matrix3 block(int a, int b_) const { return spring_block(a, b_) - prestress_block(a, b_) + turning_block(a, b_); }
  // K's symmetric part, (K_ab + K_ba^T) / 2: K itself unless the turning is included.
  Matrix3 symmetric_block(int a, int b_) const { return 0.5 * (block(a, b_) + block(b_, a).transpose()); }
  // The force on block a when every contact follows the displacement gradient `grad`:
  // f_a = -B_a^T S g + C_a^T G g + R_a g, g = grad l.
  Vector3 affine_load(int a, const Matrix3& grad) const {
    const Vector3 g = grad * branch;
    return -(b[a].transpose() * (stiffness * g)) + c(a).transpose() * (prestress * g) + turning[a] * g;
  }
  // This contact's part of V dsigma for the fluctuations q_i, q_j (6 each) on top of `grad`:
  // the force change times the branch vector plus the force times the branch vector's change.
  Matrix3 stress_change(const Matrix3& grad, const Vector6& qi, const Vector6& qj) const {
    const Vector3 g = grad * branch;
    const Vector3 points = g + b[0] * qi.head<3>() + b[1] * qi.tail<3>() + b[2] * qj.head<3>() + b[3] * qj.tail<3>();
    const Vector3 centres = g - qi.head<3>() + qj.head<3>();
    const Vector3 force_change = -(stiffness * points) + prestress * centres + turning[2] * centres;
    return force_change * branch.transpose() + force * centres.transpose();
  }
};

/// One contact linearised: `record` between spheres of radii `radius_i`, `radius_j` under the
/// Hertz-Mindlin pair `pair` (its radii set), with the tangential spring (`tangential`: the
/// no-slip law) and, with `turning`, the tangential force turning with the contact.
LinearContact linear_contact(const ContactRecord& record, const theory::HertzMindlinPair<double>& pair, double radius_i,
                             double radius_j, bool tangential, bool turning);

// The six unit compression-positive strains in Voigt order with engineering shears, as
// displacement gradients (grad = -eps).
inline std::array<Matrix3, 6> unit_gradients() {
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
  std::vector<double> radius;     // per particle, in the engine's (spatial) order, m
  std::vector<std::uint64_t> id;  // the particles' ids in that order
  std::size_t rattlers = 0;
  bool rotations = true;
  bool turning = false;  // the tangential force's turning included: K not symmetric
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

/// The network of `scene` under the no-slip law (rotations) or frictionless Hertz (without),
/// with the tangential force's turning where `turning` (no-slip only).
/// Throws InvalidArgument when no contact joins two non-rattlers.
Network linearise(const Scene& scene, bool rotations, bool turning = false);

/// The elastic tensor from the six strain loads' fluctuations: `displacement(particle, mode)`
/// (u, theta; zero for a rattler or a degree of freedom held) for the unit strain `mode`, in the
/// variational form C_ab = C_aff_ab - (f_b.q_a + f_a.q_b - q_b.K q_a) / V (a the strain, b the
/// stress): the stress of q_a, whose b-th component is C_aff_ab - f_b.q_a / V, less
/// `residual_work`(b, a) / V = q_b.r_a / V (r = f - K q). Its error is quadratic in q's,
/// e_b.K e_a / V, where the stress of q alone is linear in it: what lets an iterative solver
/// stop at a loose residual (a factor's residual is negligible and gives a zero correction).
using ParticleDisplacement = std::function<Vector6(std::uint32_t particle, std::size_t mode)>;
ElasticTensor tensor_from_displacements(const Network& network, const ParticleDisplacement& displacement,
                                        const Matrix6& residual_work);

// The network rungs (SPEC 5; linear_response.hpp): the affine field, each particle relaxed
// alone, each contact's pair relaxed alone.
ElasticTensor affine(const Network& network);
ElasticTensor local_particle(const Network& network);
ElasticTensor local_pair(const Network& network);

}  // namespace granmod::dem::detail
