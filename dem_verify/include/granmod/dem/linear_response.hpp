#pragma once
// Linear response of the contact network as it stands (issue 5): the exact elastic answer that
// the theories of SPEC 2-4 approximate, and the cheaper answers between the two (the rungs of
// the ladder: affine, each particle relaxed alone, each contacting pair relaxed alone). All of
// them linearise the same network: the packing's stiffness matrix K (3 or 6 degrees of freedom
// per particle), loaded by the six unit strains; the non-affine fluctuations q solve K q = f
// exactly (linear response) or on a small block of K (the local rungs), and the Cauchy stress
// change is read from them.
#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "granmod/dem/scene.hpp"

namespace granmod::dem {

/// A 6x6 elastic tensor in Voigt order (11, 22, 33, 23, 13, 12), compression positive, with
/// engineering shear strains: dsigma_a = C_ab deps_b (Pa), and its isotropic averages.
struct ElasticTensor {
  std::array<std::array<double, 6>, 6> stiffness;
  double bulk;      // Voigt average (C11+C22+C33 + 2(C12+C13+C23)) / 9 = (dsigma_kk/3)/de
  double shear;     // Voigt average (C11+C22+C33 - C12-C13-C23 + 3(C44+C55+C66)) / 15
  double shear_12;  // C66 = dsigma_12 / dgamma_12, what the shear probe measures

  static ElasticTensor from_stiffness(const std::array<std::array<double, 6>, 6>& stiffness);
};

enum class LinearSolver {
  automatic,           // LDL^T up to `direct_limit` degrees of freedom, conjugate gradients above
  ldlt,                // Eigen SimplicialLDLT: exact, counts floppy modes, slow fill-in at N ~ 1e4
  conjugate_gradient,  // Eigen ConjugateGradient, Jacobi preconditioner, OpenMP mat-vec
};

struct LinearResponseOptions {
  bool rotations = true;  // false: frictionless contacts (K_T = 0), translations only
  double floppy_pivot = 1e-10;  // an LDL^T pivot below this times the largest counts as floppy
  LinearSolver solver = LinearSolver::automatic;
  std::size_t direct_limit = 20'000;  // degrees of freedom (about 3,500 frictional particles)
  double cg_tolerance = 1e-6;          // relative residual |K q - f| / |f| per strain mode
  /// Converged solves of 10,000-sphere packings took up to ~15,000 iterations at 1e-6; near
  /// isostaticity (Z* ~ 4.3) CG stalls, and a cap makes it refuse in minutes rather than hours.
  std::size_t cg_max_iterations = 100'000;
};

struct LinearResponse {
  ElasticTensor elastic;
  std::size_t degrees_of_freedom;
  std::size_t contacts_used;  // between non-rattlers
  std::size_t rattlers;       // removed with their contacts
  /// LDL^T only: pivots below floppy_pivot x the largest, and largest / smallest pivot.
  std::optional<std::size_t> floppy_modes;
  std::optional<double> condition_estimate;
  /// Conjugate gradients only: the most iterations and the worst relative residual over the
  /// six strain modes.
  std::optional<std::size_t> iterations;
  std::optional<double> residual;
  std::string solver;
};

/// Kept: the normal and tangential contact stiffnesses K_N(delta), K_T(delta) acting on the
/// relative displacement of the contact points (translations and rotations), and the prestress
/// term (P/l) of the normal force turning with the branch vector; the stress change includes
/// the change of the branch vectors and of the volume (the O(p) terms of SPEC 7). Left out:
/// the turning of the tangential forces already carried and the change of the lever arms, both
/// O(|T| / (K_T l)). Rattlers (stats/ rule) and their contacts are removed; the three rigid
/// translations are removed by holding one particle. Throws granmod::InvalidArgument when
/// nothing is left to solve, or when conjugate gradients do not converge (a network close to
/// floppy: the LDL^T solver then counts the floppy modes).
LinearResponse linear_response(const Scene& scene, const LinearResponseOptions& options = {});

/// The approximations below the linear response, on the same linearised network.
enum class NetworkApproximation {
  affine,          // q = 0: every contact follows the average strain (an upper bound)
  local_particle,  // each particle relaxed alone, its neighbours moving affinely
  local_pair,      // each contacting pair relaxed together, their neighbours moving affinely
};

/// Throws granmod::InvalidArgument when the packing has no contacts between non-rattlers.
ElasticTensor network_approximation(const Scene& scene, NetworkApproximation approximation, bool rotations = true);

}  // namespace granmod::dem
