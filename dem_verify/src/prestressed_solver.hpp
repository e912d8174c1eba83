#pragma once
// The exact linear solve of a prestressed contact network (issue 19): K = K0 - G, with K0 the
// contact springs and G the prestress term, both positive semi-definite. K itself is symmetric
// indefinite (G acting on the springs' floppy directions), so a plain Cholesky of K fails and a
// shifted one changes the answer. Here MINRES, the Krylov method for symmetric indefinite
// systems, runs on K as it is, preconditioned by a supernodal Cholesky (CHOLMOD) of K0 + G:
// that matrix is positive semi-definite and K0 - G <= K0 + G, so the preconditioned spectrum
// lies in [-1, 1] and MINRES needs few iterations. Private to dem_verify.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cstddef>
#include <string>

namespace granmod::dem::detail {

/// The system on the unit-diagonal scale: with S = diag(K0 + G)^-1/2, the matrices S K S and
/// S (K0 + G) S (full symmetric storage) and S itself; the loads and answers stay unscaled.
/// With the tangential forces' turning K is not symmetric: restarted GMRES then takes MINRES's
/// place, preconditioned by the sparse LU of S K S itself (sparse_lu.hpp, in the Cholesky
/// factor's order), and the negative modes are not counted. (With the Cholesky of K0 + G it
/// needed 2,000 iterations at 10,000 spheres: on the mechanisms K0 vanishes, and G and the
/// turning are of one size.)
struct PrestressedSystem {
  Eigen::SparseMatrix<double> stiffness;  // S (K0 - G) S, or S K S with the turning
  Eigen::SparseMatrix<double> resisting;  // S (K0 + G) S
  Eigen::VectorXd scale;                  // S
  bool symmetric = true;                  // false with the turning: GMRES
};

struct PrestressedSolveOptions {
  double residual = 1e-10;             // |f - K q| / |f| per load, on the unscaled, unshifted system
  std::size_t max_iterations = 2'000;  // MINRES (GMRES) iterations per pass and load
  std::size_t max_refinements = 4;     // passes of MINRES (GMRES) on the remaining residual
  /// A pivot of the scaled K0 + G (unit diagonal) below this is a floppy mode: neither the springs
  /// nor the prestress resist it.
  double floppy_pivot = 1e-8;
  /// Negative Ritz values whose part of the work f.q exceeds this share of the load's reference
  /// work are negative modes that the load excites.
  double excited_share = 1e-6;
};

struct PrestressedSolve {
  Eigen::MatrixXd solution;     // one column per load
  std::size_t iterations = 0;   // the most MINRES iterations (all passes) over the loads
  std::size_t refinements = 0;  // passes after the first, the most over the loads
  double residual = 0.0;        // the worst |f - K q| / |f| over the loads
  std::size_t floppy_modes = 0;
  std::size_t negative_modes_excited = 0;  // distinct negative Ritz values, the most over the loads
  double negative_work_fraction = 0.0;     // |negative part of f.q| / reference work, the worst load
  double condition_estimate = 0.0;         // largest / smallest non-floppy pivot of scaled K0 + G
  double shift = 0.0;                      // added to the scaled K0 + G's unit diagonal
  double factor_nonzeros = 0.0;
  double factor_flops = 0.0;
  double factor_peak_bytes = 0.0;  // CHOLMOD's own peak allocation
  double lu_nonzeros = 0.0;        // with the turning: the LU preconditioner's (sparse_lu.hpp)
  double lu_flops = 0.0;
  std::string ordering;
  double seconds_order = 0.0, seconds_factor = 0.0, seconds_solve = 0.0;
};

/// Solves K q = f for every column of `loads`. `reference_work` (one per load, J) is the scale
/// against which the negative modes' part of f.q is judged (the affine energy of the strain:
/// the volume times its affine modulus). Throws granmod::InvalidArgument when the
/// preconditioner cannot be factorised or the residual is not reached.
PrestressedSolve solve_prestressed(const PrestressedSystem& system, const Eigen::MatrixXd& loads,
                                   const Eigen::VectorXd& reference_work, const PrestressedSolveOptions& options = {});

/// Sets the number of OpenBLAS threads when the BLAS in use is OpenBLAS (no effect otherwise).
void set_blas_threads(int threads);

/// The process's peak resident memory so far, bytes.
double peak_resident_bytes();

}  // namespace granmod::dem::detail
