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
#include <vector>

namespace granmod::dem::detail {

/// The six loads' vectors side by side, row-major: each matrix row meets its neighbours' six
/// values in one cache line, and the matrix is read once per iteration for all.
using LoadBlock = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

/// A sparse matrix of dense `block` x `block` pieces (block compressed rows: a particle's
/// degrees of freedom are one block, 6 with rotations, 3 without), stored row-major within each
/// piece. One column index per piece rather than per entry: the product reads a third less
/// memory than compressed rows and multiplies small dense blocks.
struct BlockSparseMatrix {
  int block = 1;               // 1, 3 or 6
  std::vector<int> outer{0};   // per block row: where its pieces start in `inner`; one more at the end
  std::vector<int> inner;      // each piece's block column
  std::vector<double> values;  // block * block per piece
  Eigen::Index rows() const { return static_cast<Eigen::Index>(outer.size() - 1) * block; }
  Eigen::VectorXd diagonal() const;
  /// out = K in, block row by block row over the OpenMP threads: each row's sum in one order,
  /// so the result does not depend on their number.
  void multiply(const LoadBlock& in, LoadBlock& out, int threads = 0) const;
};

/// `k` (square, rows a multiple of `block`) in pieces of `block` x `block`.
BlockSparseMatrix block_sparse(const Eigen::SparseMatrix<double, Eigen::RowMajor>& k, int block);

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
  int threads = 0;  // OpenMP threads (0: OpenMP's default); the answer does not depend on them
};

struct BlockCgResult {
  LoadBlock solution;
  std::size_t iterations = 0;
  bool converged = false;
  std::string stopped;  // why it gave up, when it did
};

/// Gives up (converged false) on a diagonal entry that is not positive, a search direction of
/// non-positive curvature (with positive_curvature; of zero curvature always), the cap, or the
/// prediction.
/// `loads`: six columns.
BlockCgResult block_conjugate_gradient(const BlockSparseMatrix& k, const Eigen::MatrixXd& loads,
                                       const BlockCgOptions& options);

}  // namespace granmod::dem::detail
