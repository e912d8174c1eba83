#pragma once
// A sparse LU (UMFPACK, Debian libsuitesparse-dev) of a square matrix that is not symmetric:
// with the tangential forces' turning the scaled stiffness S K S is not (prestressed_solver.hpp),
// and its own LU, not the Cholesky factor of its symmetric K0 + G, is what makes GMRES converge
// in a few iterations where the mechanisms leave K0 + G a poor guide. Private to dem_verify.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <vector>

namespace granmod::dem::detail {

class SparseLu {
 public:
  /// Factorises m + shift I, the shift the first of first_shift x 100^k (up to 1e-6 of m's unit
  /// diagonal) at which no pivot is exactly zero: m is singular on the floppy modes, which move
  /// no contact, and a shift far below every resisted pivot leaves the rest as they are.
  /// `column_order` (a permutation of the columns, e.g. a Cholesky factor's fill-reducing one
  /// of the matrix's symmetric part) is kept, with pivots taken on the diagonal where they are
  /// large enough (UMFPACK's symmetric strategy). Throws granmod::InvalidArgument where no
  /// shift works or memory runs out.
  SparseLu(const Eigen::SparseMatrix<double>& m, const std::vector<int>& column_order, double first_shift);
  ~SparseLu();
  SparseLu(const SparseLu&) = delete;
  SparseLu& operator=(const SparseLu&) = delete;

  /// (m + shift I)^-1 b, column by column.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;

  double shift() const { return shift_; }
  double nonzeros() const { return nonzeros_; }  // of L and U together
  double flops() const { return flops_; }        // of the numeric factorisation

 private:
  Eigen::SparseMatrix<double> shifted_;
  void* numeric_ = nullptr;
  double shift_ = 0.0, nonzeros_ = 0.0, flops_ = 0.0;
};

}  // namespace granmod::dem::detail
