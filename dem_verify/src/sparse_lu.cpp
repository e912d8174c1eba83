#include "sparse_lu.hpp"

#include <umfpack.h>

#include <array>
#include <string>

#include "granmod/base/errors.hpp"

namespace granmod::dem::detail {

namespace {

using Control = std::array<double, UMFPACK_CONTROL>;
using Info = std::array<double, UMFPACK_INFO>;

Control lu_control() {
  Control control{};
  umfpack_di_defaults(control.data());
  // The symmetric strategy keeps the given column order and prefers diagonal pivots (K is
  // symmetric but for the turning, of the order |T| / (K_T l)): L and U hold twice the Cholesky
  // factor's non-zeros where the diagonal serves (mu_prep 0), up to 4.6 times where the
  // mechanisms' small diagonal makes it pivot off it (mu_prep 1); the unsymmetric strategy
  // (COLAMD) took 4x this one's flops on a 2,000-sphere packing.
  control[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_SYMMETRIC;
  control[UMFPACK_ORDERING] = UMFPACK_ORDERING_GIVEN;
  control[UMFPACK_IRSTEP] = 0;  // GMRES around it refines
  return control;
}

std::string status_text(int status) {
  return status == UMFPACK_ERROR_out_of_memory ? "out of memory" : "UMFPACK status " + std::to_string(status);
}

}  // namespace

SparseLu::SparseLu(const Eigen::SparseMatrix<double>& m, const std::vector<int>& column_order, double first_shift) {
  const Control control = lu_control();
  Eigen::SparseMatrix<double> identity(m.rows(), m.cols());
  identity.setIdentity();
  Info info{};
  for (double shift = first_shift > 0 ? first_shift : 1e-12;; shift *= 100) {
    shifted_ = m + shift * identity;
    shifted_.makeCompressed();
    const int* p = shifted_.outerIndexPtr();
    const int* i = shifted_.innerIndexPtr();
    const double* x = shifted_.valuePtr();
    void* symbolic = nullptr;
    const int n = static_cast<int>(m.rows());
    int status = umfpack_di_qsymbolic(n, n, p, i, x, column_order.data(), &symbolic, control.data(), info.data());
    if (status == UMFPACK_OK) status = umfpack_di_numeric(p, i, x, symbolic, &numeric_, control.data(), info.data());
    umfpack_di_free_symbolic(&symbolic);
    if (status == UMFPACK_OK) {
      shift_ = shift;
      nonzeros_ = info[UMFPACK_LNZ] + info[UMFPACK_UNZ];
      flops_ = info[UMFPACK_FLOPS];
      return;
    }
    umfpack_di_free_numeric(&numeric_);
    if (status != UMFPACK_WARNING_singular_matrix || shift >= 1e-6) {
      throw InvalidArgument("linear response: the LU of the scaled K with the tangential turning failed (" +
                            (status == UMFPACK_WARNING_singular_matrix
                                 ? "singular even shifted by " + format_number(shift)
                                 : status_text(status)) +
                            ")");
    }
  }
}

SparseLu::~SparseLu() { umfpack_di_free_numeric(&numeric_); }

Eigen::MatrixXd SparseLu::solve(const Eigen::MatrixXd& b) const {
  const Control control = lu_control();
  Info info{};
  Eigen::MatrixXd x(b.rows(), b.cols());
  for (Eigen::Index c = 0; c < b.cols(); ++c) {
    const int status =
        umfpack_di_solve(UMFPACK_A, shifted_.outerIndexPtr(), shifted_.innerIndexPtr(), shifted_.valuePtr(),
                         x.col(c).data(), b.col(c).data(), numeric_, control.data(), info.data());
    if (status != UMFPACK_OK)
      throw InvalidArgument("linear response: the LU solve with the tangential turning failed (" + status_text(status) +
                            ")");
  }
  return x;
}

}  // namespace granmod::dem::detail
