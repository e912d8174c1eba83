#pragma once
// Conjugate gradients for the six strain loads of the linear response in lockstep: one sparse
// matrix times the block of search directions per iteration, each column with its own step
// lengths, Jacobi-preconditioned (the inverses of K's diagonal blocks, one per particle, saved
// 9 % of the iterations on a 10,000-sphere mu_prep 0 packing and cost more than that). Used where the network is well
// conditioned (linear_response.hpp, the automatic solver): there it costs a fraction of a factor.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cstddef>
#include <string>

namespace granmod::dem::detail {

struct BlockCgOptions {
  double tolerance = 1e-6;  // |K x - b| / |b| per column
  std::size_t max_iterations = 100'000;
  /// Every this many iterations (0: never), the iterations needed are predicted from the worst
  /// column's residual so far, as if it kept falling at its mean rate; past max_iterations
  /// the solve gives up there rather than at the cap.
  std::size_t predict_at = 0;
  /// Give up on a direction of non-positive curvature (K indefinite along it, the prestress
  /// beating the springs): the automatic choice then factorises. Off, the iteration goes on
  /// through it, as plain CG does on a consistent indefinite system.
  bool positive_curvature = true;
};

struct BlockCgResult {
  Eigen::MatrixXd solution;
  std::size_t iterations = 0;
  bool converged = false;
  std::string stopped;  // why it gave up, when it did
};

/// Gives up (converged false) on a diagonal entry that is not positive, a search direction of
/// non-positive curvature (with positive_curvature; of zero curvature always), the cap, or the
/// prediction.
/// `loads`: six columns.
BlockCgResult block_conjugate_gradient(const Eigen::SparseMatrix<double, Eigen::RowMajor>& k,
                                       const Eigen::MatrixXd& loads, const BlockCgOptions& options);

}  // namespace granmod::dem::detail
