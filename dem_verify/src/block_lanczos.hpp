#pragma once
// Block Lanczos for the largest eigenpairs of a symmetric operator A given by its products with
// blocks of vectors: the shift-invert operator of the modes (modes.cpp), where one solve with a
// block of 16-32 vectors reads the factor once and costs a fifth of as many single solves per
// vector (10,000 spheres: 0.0072 s against 0.034 s). Full reorthogonalisation, by classical
// Gram-Schmidt twice over the whole basis in matrix products (Giraud, Langou and Rozloznik
// 2005: twice is enough), so that the Ritz pairs and their residual bounds stay those of an
// orthonormal basis. The basis holds at most `max_vectors`; `restart` keeps the best Ritz
// vectors of a full one and goes on from its residual block (thick restart: Wu and Simon 2000;
// in blocks, Zhou and Saad 2008). Private to dem_verify.
#include <Eigen/Dense>
#include <cstddef>
#include <functional>

namespace granmod::dem::detail {

class BlockLanczos {
 public:
  using Apply = std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>;

  // `start`: n x b, of full column rank (orthonormalised here); b is the block size.
  BlockLanczos(Apply apply, const Eigen::MatrixXd& start, Eigen::Index max_vectors);

  // One product with the newest block and one block more in the basis. False where the basis
  // would pass max_vectors (nothing changed) or where the new block has lost rank: the basis
  // spans an invariant subspace, or nearly, and stops there, every vector in it multiplied.
  bool extend();

  // The `wanted` largest Ritz values of the vectors multiplied so far (descending), their
  // coefficients in the basis and the residual norms |A y - theta y| of each unit Ritz vector y.
  struct Ritz {
    Eigen::VectorXd values;
    Eigen::MatrixXd coefficients;
    Eigen::VectorXd residuals;
  };
  Ritz ritz(Eigen::Index wanted) const;
  Eigen::MatrixXd vectors(const Ritz& ritz) const;  // n x wanted, orthonormal columns

  // Where the basis is full: it becomes the `keep` largest Ritz vectors Y and the residual block
  // Q (the projected matrix: their values on the diagonal, Q^T A Y below), from which extend goes on.
  void restart(Eigen::Index keep);
  bool full() const { return !invariant_ && multiplied_ + 2 * block_ > basis_.cols(); }

  Eigen::Index multiplied() const { return multiplied_; }     // basis vectors multiplied by A
  std::size_t applications() const { return applications_; }  // vectors multiplied by A

 private:
  Apply apply_;
  Eigen::Index block_;
  Eigen::MatrixXd basis_;      // n x max_vectors; the first multiplied_ + block_ in use (multiplied_ once invariant)
  Eigen::MatrixXd projected_;  // V^T A V, column blocks filled as they are multiplied; the last
                               // block's row below them is the new block's R (after a restart,
                               // the kept Ritz values on the diagonal and their coupling below)
  Eigen::Index multiplied_ = 0;
  bool invariant_ = false;
  std::size_t applications_ = 0;
};

}  // namespace granmod::dem::detail
