#include "block_lanczos.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "granmod/base/errors.hpp"

// The Fortran BLAS's dgemm and dtrsm (Debian's libblas.so.3: OpenBLAS here); not cblas_dgemm, which
// GSL's own reference CBLAS, linked before it, would answer.
extern "C" void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                       const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
                       const double* beta, double* c, const int* ldc);
// LAPACK's dsyevr (OpenBLAS's here): the eigenpairs of a symmetric matrix.
extern "C" void dsyevr_(const char* jobz, const char* range, const char* uplo, const int* n, double* a, const int* lda,
                        const double* vl, const double* vu, const int* il, const int* iu, const double* abstol, int* m,
                        double* w, double* z, const int* ldz, int* isuppz, double* work, const int* lwork, int* iwork,
                        const int* liwork, int* info);
extern "C" void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m,
                       const int* n, const double* alpha, const double* a, const int* lda, double* b, const int* ldb);

namespace granmod::dem::detail {

namespace {

// Through the system's BLAS (OpenBLAS: kernels for this processor, and its threads), as the
// factor's solves: Eigen's own product, built for baseline x86-64, is slower on these tall
// blocks than the block's solve itself.
// The coefficients v^T w of w on the columns [first, first + count) of v.
Eigen::MatrixXd coefficients_on(const Eigen::MatrixXd& v, Eigen::Index first, Eigen::Index count,
                                const Eigen::MatrixXd& w) {
  Eigen::MatrixXd c(count, w.cols());
  const char transpose = 'T', plain = 'N';
  const int rows = static_cast<int>(count), columns = static_cast<int>(w.cols()), inner = static_cast<int>(v.rows());
  const double one = 1.0, zero = 0.0;
  dgemm_(&transpose, &plain, &rows, &columns, &inner, &one, v.data() + first * v.rows(), &inner, w.data(), &inner,
         &zero, c.data(), &rows);
  return c;
}

// w <- alpha v c + beta w, c's rows the columns [first, first + c.rows()) of v (w is not read
// where beta is 0).
void span_product(const Eigen::MatrixXd& v, Eigen::Index first, const Eigen::MatrixXd& c, double alpha, double beta,
                  Eigen::MatrixXd& w) {
  const char plain = 'N';
  const int rows = static_cast<int>(w.rows()), columns = static_cast<int>(w.cols()), inner = static_cast<int>(c.rows());
  dgemm_(&plain, &plain, &rows, &columns, &inner, &alpha, v.data() + first * v.rows(), &rows, c.data(), &inner, &beta,
         w.data(), &rows);
}

// Q R = w by Householder reflections: Q n x b with orthonormal columns, R b x b upper triangular.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> householder_qr(const Eigen::MatrixXd& w) {
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(w);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(w.rows(), w.cols());
  Eigen::MatrixXd r = qr.matrixQR().topRows(w.cols()).triangularView<Eigen::Upper>();
  return {std::move(q), std::move(r)};
}

// Q R = w by Cholesky QR twice (Yamamoto et al. 2015: orthonormal to round-off where the
// condition number of w is below about eps^(-1/2)): two products where Householder takes b
// passes over w; Householder where the first Gram matrix's pivots say w is worse conditioned.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> thin_qr(const Eigen::MatrixXd& w) {
  Eigen::MatrixXd q = w, r = Eigen::MatrixXd::Identity(w.cols(), w.cols());
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::MatrixXd gram = coefficients_on(q, 0, q.cols(), q);
    const Eigen::LLT<Eigen::MatrixXd> cholesky(gram);
    if (cholesky.info() != Eigen::Success) return householder_qr(w);
    const Eigen::MatrixXd u = cholesky.matrixU();
    const Eigen::VectorXd pivots = u.diagonal();
    if (pass == 0 && !(pivots.minCoeff() > 1e-6 * pivots.maxCoeff())) return householder_qr(w);
    const char right = 'R', upper = 'U', plain = 'N';  // q <- q u^-1
    const int rows = static_cast<int>(q.rows()), columns = static_cast<int>(q.cols());
    const double one = 1.0;
    dtrsm_(&right, &upper, &plain, &plain, &rows, &columns, &one, u.data(), &columns, q.data(), &rows);
    r = u * r;
  }
  return {std::move(q), std::move(r)};
}

// The `wanted` largest eigenvalues of the symmetric `a` (descending) and their unit eigenvectors,
// by LAPACK's dsyevr over the whole spectrum (relatively robust representations, O(m^2) after the
// reduction to tridiagonal form; for a part of it dsyevr bisects and iterates inverse, slower here
// for hundreds of pairs): Eigen's QR iteration took most of the time of a 500-mode run.
void largest_eigenpairs(Eigen::MatrixXd a, Eigen::Index wanted, Eigen::VectorXd& values, Eigen::MatrixXd& vectors) {
  const char jobz = 'V', range = 'A', uplo = 'L';
  const int n = static_cast<int>(a.rows());
  const double unused = 0.0, abstol = 0.0;
  const int unused_index = 0;
  int found = 0, info = 0;
  Eigen::VectorXd w(n);
  Eigen::MatrixXd z(n, n);
  std::vector<int> support(2 * static_cast<std::size_t>(n));
  const auto solve = [&](double* work, int lwork, int* iwork, int liwork) {
    dsyevr_(&jobz, &range, &uplo, &n, a.data(), &n, &unused, &unused, &unused_index, &unused_index, &abstol, &found,
            w.data(), z.data(), &n, support.data(), work, &lwork, iwork, &liwork, &info);
  };
  double work_size = 0.0;  // the workspace query first
  int iwork_size = 0;
  solve(&work_size, -1, &iwork_size, -1);
  std::vector<double> work(static_cast<std::size_t>(work_size));
  std::vector<int> iwork(static_cast<std::size_t>(iwork_size));
  solve(work.data(), static_cast<int>(work.size()), iwork.data(), static_cast<int>(iwork.size()));
  if (info != 0 || found != n)
    throw InvalidArgument("block Lanczos: the projected eigenproblem failed (LAPACK dsyevr, info " +
                          std::to_string(info) + ")");
  values = w.tail(wanted).reverse();
  vectors = z.rightCols(wanted).rowwise().reverse();
}

// The block has lost rank where a pivot of R is round-off beside its largest.
bool full_rank(const Eigen::MatrixXd& r) {
  const Eigen::VectorXd pivots = r.diagonal().cwiseAbs();
  return pivots.minCoeff() > 1e-10 * pivots.maxCoeff();
}

}  // namespace

BlockLanczos::BlockLanczos(Apply apply, const Eigen::MatrixXd& start, Eigen::Index max_vectors)
    : apply_(std::move(apply)), block_(start.cols()) {
  if (block_ < 1 || max_vectors < 2 * block_ || max_vectors > start.rows())
    throw InvalidArgument("block Lanczos: the basis must hold two blocks and no more vectors than rows");
  auto [q, r] = thin_qr(start);
  if (!full_rank(r)) throw InvalidArgument("block Lanczos: the start block has dependent columns");
  // Columns are written before they are read: the basis is allocated, not cleared, so that the
  // memory of the columns never used is never touched.
  basis_.resize(start.rows(), max_vectors);
  basis_.leftCols(block_) = q;
  projected_ = Eigen::MatrixXd::Zero(max_vectors, max_vectors);
}

bool BlockLanczos::extend() {
  const Eigen::Index used = multiplied_ + block_;
  if (invariant_ || full()) return false;
  Eigen::MatrixXd w = apply_(basis_.middleCols(multiplied_, block_));
  applications_ += static_cast<std::size_t>(block_);
  // The recurrence's two blocks first, then the whole basis; that pass again (twice at most)
  // where it took most of a column (Daniel, Gragg, Kaufman and Stewart 1976: norm below
  // 1/sqrt(2) of before), so one pass over the basis, not two, where the recurrence has done
  // its work, and more where a column is near the basis's span.
  Eigen::MatrixXd coefficients = Eigen::MatrixXd::Zero(used, block_);
  const Eigen::Index recent = std::min(used, 2 * block_);
  coefficients.bottomRows(recent) = coefficients_on(basis_, used - recent, recent, w);
  span_product(basis_, used - recent, coefficients.bottomRows(recent), -1.0, 1.0, w);
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::VectorXd before = w.colwise().norm();
    const Eigen::MatrixXd again = coefficients_on(basis_, 0, used, w);
    span_product(basis_, 0, again, -1.0, 1.0, w);
    coefficients += again;
    if ((w.colwise().norm().transpose().array() >= before.array() / std::sqrt(2.0)).all()) break;
  }
  auto [q, r] = thin_qr(w);
  projected_.block(0, multiplied_, used, block_) = coefficients;
  projected_.block(used, multiplied_, block_, block_) = r;
  multiplied_ = used;
  // A V = V T + W holds with W = Q R whatever Q's columns: where R has lost rank the basis is
  // (nearly) invariant and stops, its Ritz pairs' residuals read from this R.
  invariant_ = !full_rank(r);
  if (invariant_) return false;
  basis_.middleCols(used, block_) = q;
  return true;
}

BlockLanczos::Ritz BlockLanczos::ritz(Eigen::Index wanted) const {
  const Eigen::Index m = multiplied_;
  if (wanted < 1 || wanted > m) throw InvalidArgument("block Lanczos: more Ritz pairs wanted than vectors multiplied");
  // V^T A V is symmetric; its computed columns hold the reorthogonalisation's round-off
  // above the block tridiagonal band, which the symmetric part keeps to that order.
  const Eigen::MatrixXd t = projected_.topLeftCorner(m, m);
  Ritz out;
  largest_eigenpairs(0.5 * (t + t.transpose()), wanted, out.values, out.coefficients);
  // A V = V T + Q B with Q the newest block, orthonormal, and B the row of blocks below T: the
  // last block's R alone (zero to its left), or a restart's coupling. The residual of V s is Q B s.
  out.residuals = (projected_.block(m, 0, block_, m) * out.coefficients).colwise().norm().transpose();
  return out;
}

Eigen::MatrixXd BlockLanczos::vectors(const Ritz& ritz) const {
  return basis_.leftCols(ritz.coefficients.rows()) * ritz.coefficients;
}

void BlockLanczos::restart(Eigen::Index keep) {
  const Eigen::Index m = multiplied_;
  if (!full()) throw InvalidArgument("block Lanczos: a restart needs a full basis");
  if (keep < 1 || keep + 2 * block_ > basis_.cols() || keep > m - block_)
    throw InvalidArgument("block Lanczos: a restart keeps at least one Ritz vector and leaves room for two blocks");
  const Ritz kept = ritz(keep);
  // A Y = Y Theta + Q B S with Y = V S, so that [Y Q] is a basis whose projected matrix is Theta
  // beside the coupling B S, and the relation A V = V T + Q B holds on.
  const Eigen::MatrixXd coupling = projected_.block(m, 0, block_, m) * kept.coefficients;
  const Eigen::MatrixXd residual_block = basis_.middleCols(m, block_);
  Eigen::MatrixXd kept_vectors(basis_.rows(), keep);
  span_product(basis_, 0, kept.coefficients, 1.0, 0.0, kept_vectors);
  basis_.leftCols(keep) = kept_vectors;
  basis_.middleCols(keep, block_) = residual_block;
  projected_.setZero();
  projected_.diagonal().head(keep) = kept.values;
  projected_.block(keep, 0, block_, keep) = coupling;
  projected_.block(0, keep, keep, block_) = coupling.transpose();
  multiplied_ = keep;
}

}  // namespace granmod::dem::detail
