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
#include <vector>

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
  automatic,  // conjugate gradients where Z* is 1 above isostatic and they promise to be cheap, else cholmod_minres
  cholmod_minres,      // MINRES on K, preconditioned by CHOLMOD's supernodal LL^T of K0 + G: exact, fast
  ldlt,                // Eigen SimplicialLDLT of K: exact, counts negative and floppy pivots, slow fill-in
  conjugate_gradient,  // conjugate gradients on the six loads in lockstep, Jacobi preconditioner, OpenMP mat-vec
};

struct LinearResponseOptions {
  bool rotations = true;  // false: frictionless contacts (K_T = 0), translations only
  /// The tangential forces turning with their contacts (the DEM projects its springs into the
  /// turned tangent plane), terms of order |T| / (K_T l) beside the prestress term's P / (K l):
  /// K is then not symmetric, and cholmod_minres (the only solver that takes it) runs restarted
  /// GMRES in MINRES's place, with the same preconditioner. No-slip (rotations) only.
  bool tangential_turning = false;
  LinearSolver solver = LinearSolver::automatic;
  /// A pivot of the unit-diagonal (scaled) matrix below this in magnitude is a floppy mode
  /// (cholmod_minres: of K0 + G; ldlt: of K, where a pivot below -floppy_pivot is negative).
  double floppy_pivot = 1e-8;
  double residual = 1e-10;  // cholmod_minres: |f - K q| / |f| per strain mode, unshifted K
  /// Conjugate gradients: relative residual |K q - f| / |f| per strain mode; the automatic
  /// choice's, on the well-conditioned networks it takes CG for. The moduli come from the
  /// variational form, whose error is quadratic in q's: at 3e-5 they were within 1.5e-7 of the
  /// factor's on packings of 2,000 and 10,000 spheres 2 above isostatic (bench/README.md); a
  /// near-isostatic network (the `cg` solver asked for by name) needs the tighter 1e-6.
  double cg_tolerance = 1e-6;
  double automatic_cg_tolerance = 3e-5;
  /// Converged solves of 10,000-sphere packings took up to ~15,000 iterations at 1e-6; near
  /// isostaticity (Z* ~ 4.3) CG stalls, and a cap makes it refuse in minutes rather than hours.
  std::size_t cg_max_iterations = 100'000;
  int threads = 0;  // OpenBLAS threads for the factorisation, OpenMP's for CG (0: their own defaults)
};

/// Wall time of each stage of the solve, seconds (order and factor are zero for CG).
struct LinearResponseStages {
  double assemble = 0, order = 0, factor = 0, solve = 0;
};

struct LinearResponse {
  ElasticTensor elastic;
  std::size_t degrees_of_freedom;
  std::size_t contacts_used;  // between non-rattlers
  std::size_t rattlers;       // removed with their contacts
  std::string solver;
  /// The worst relative residual |f - K q| / |f| over the six strain modes, unshifted K.
  double residual = 0.0;
  /// cholmod_minres: tiny pivots of the scaled K0 + G (modes that neither springs nor prestress
  /// resist); ldlt: tiny pivots of the scaled K. Null with CG.
  std::optional<std::size_t> floppy_modes;
  /// ldlt only: the negative pivots of the scaled K, its exact count of negative modes (Sylvester).
  std::optional<std::size_t> negative_modes;
  /// cholmod_minres only: negative Ritz values of the preconditioned K (the Lanczos process of
  /// MINRES, started from each strain's load) that change that strain's modulus by more than
  /// 1e-6 of its affine value (the most over the six strains), and the change they make
  /// together, as that fraction (the worst strain).
  std::optional<std::size_t> negative_modes_excited;
  std::optional<double> negative_work_fraction;
  /// Largest / smallest non-floppy pivot of the scaled matrix factorised (direct solvers).
  std::optional<double> condition_estimate;
  /// Iterative solvers: the most iterations over the six strain modes (all refinement passes).
  std::optional<std::size_t> iterations;
  std::optional<std::size_t> refinements;      // cholmod_minres: passes after the first
  std::optional<double> factor_nonzeros;       // direct solvers: non-zeros of the factor L
  std::optional<double> factor_flops;          // cholmod_minres: floating-point operations of the factorisation
  std::optional<double> factor_peak_bytes;     // cholmod_minres: CHOLMOD's peak allocation
  std::optional<double> preconditioner_shift;  // cholmod_minres: added to the unit diagonal
  /// cholmod_minres with the tangential turning: non-zeros of L and U and floating-point
  /// operations of the preconditioner, the LU of the scaled K itself (in the Cholesky's order).
  std::optional<double> lu_nonzeros;
  std::optional<double> lu_flops;
  std::optional<std::string> ordering;  // cholmod_minres: the fill-reducing ordering chosen
  double peak_memory_bytes = 0.0;       // the process's peak resident memory after the solve
  LinearResponseStages stages;
  /// A load that excites negative modes: the network is unstable under that strain and the
  /// linear answer is a saddle point, not a relaxed state.
  bool unstable = false;
  std::vector<std::string> warnings;
};

/// Kept: the normal and tangential contact stiffnesses K_N(delta), K_T(delta) acting on the
/// relative displacement of the contact points (translations and rotations), and the prestress
/// term (P/l) of the normal force turning with the branch vector; the stress change includes
/// the change of the branch vectors and of the volume (the O(p) terms of SPEC 7). Left out:
/// the turning of the tangential forces already carried and the change of the lever arms, both
/// O(|T| / (K_T l)). Rattlers (stats/ rule) and their contacts are removed; the three rigid
/// translations are removed by holding one particle. Throws granmod::InvalidArgument when
/// nothing is left to solve, or when an iterative solver does not reach its residual.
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
