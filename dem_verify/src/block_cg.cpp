#include "block_cg.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "granmod/base/errors.hpp"

namespace granmod::dem::detail {
namespace {

using Sparse = Eigen::SparseMatrix<double, Eigen::RowMajor>;
// The six strain loads' vectors side by side, row-major: each matrix row meets its
// neighbours' six values in one cache line, and the matrix is read once per iteration for all.
constexpr Eigen::Index block_columns = 6;
using Block = Eigen::Matrix<double, Eigen::Dynamic, block_columns, Eigen::RowMajor>;
using Columns = Eigen::Matrix<double, block_columns, 1>;

// out = K in, row by row over the OpenMP threads: each row's sum in one order, so the result
// does not depend on their number.
void multiply(const Sparse& k, const Block& in, Block& out) {
  constexpr Eigen::Index columns = block_columns;
  const double* values = k.valuePtr();
  const int* inner = k.innerIndexPtr();
  const int* outer = k.outerIndexPtr();
#pragma omp parallel for schedule(static)
  for (Eigen::Index row = 0; row < k.rows(); ++row) {
    double* target = out.data() + row * columns;
    std::fill(target, target + columns, 0.0);
    for (int at = outer[row]; at < outer[row + 1]; ++at) {
      const double* source = in.data() + static_cast<Eigen::Index>(inner[at]) * columns;
      for (Eigen::Index j = 0; j < columns; ++j) target[j] += values[at] * source[j];
    }
  }
}

// Column sums of a .* b, in one order.
Columns column_dots(const Block& a, const Block& b) { return a.cwiseProduct(b).colwise().sum().transpose(); }

}  // namespace

BlockCgResult block_conjugate_gradient(const Sparse& k, const Eigen::MatrixXd& loads, const BlockCgOptions& options) {
  BlockCgResult result;
  if (loads.cols() != block_columns) throw InvalidArgument("conjugate gradients: six loads expected");
  const Eigen::Index n = loads.rows(), columns = block_columns;
  const Eigen::VectorXd diagonal = k.diagonal();
  if (!(diagonal.minCoeff() > 0)) {
    result.stopped = "a diagonal entry of K is not positive";
    return result;
  }
  const Eigen::VectorXd inverse_diagonal = diagonal.cwiseInverse();
  Block product(n, columns);
  Block residual = loads;
  Block solution = Block::Zero(n, columns);
  Block preconditioned = inverse_diagonal.asDiagonal() * residual;
  Block direction = preconditioned;
  Columns rz = column_dots(residual, preconditioned);
  const Columns load_norms = column_dots(residual, residual).cwiseSqrt();
  std::vector<bool> done(static_cast<std::size_t>(columns));
  for (Eigen::Index j = 0; j < columns; ++j) done[static_cast<std::size_t>(j)] = load_norms[j] == 0;
  while (std::find(done.begin(), done.end(), false) != done.end()) {
    if (result.iterations >= options.max_iterations) {
      result.stopped = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
      return result;
    }
    multiply(k, direction, product);
    ++result.iterations;
    const Columns curvature = column_dots(direction, product);
    Columns step = Columns::Zero();
    for (Eigen::Index j = 0; j < columns; ++j) {
      if (done[static_cast<std::size_t>(j)]) continue;
      if (options.positive_curvature ? !(curvature[j] > 0) : !(curvature[j] != 0)) {
        result.stopped = "K is not positive along a search direction";
        return result;
      }
      step[j] = rz[j] / curvature[j];
    }
    solution += direction * step.asDiagonal();
    residual -= product * step.asDiagonal();
    const Columns norms = column_dots(residual, residual).cwiseSqrt();
    double worst = 0.0;
    for (Eigen::Index j = 0; j < columns; ++j) {
      if (done[static_cast<std::size_t>(j)]) continue;
      worst = std::max(worst, norms[j] / load_norms[j]);
      if (norms[j] <= options.tolerance * load_norms[j]) done[static_cast<std::size_t>(j)] = true;
    }
    preconditioned = inverse_diagonal.asDiagonal() * residual;
    const Columns next = column_dots(residual, preconditioned);
    Columns ratio = Columns::Zero();
    for (Eigen::Index j = 0; j < columns; ++j) {
      if (!done[static_cast<std::size_t>(j)]) ratio[j] = next[j] / rz[j];
    }
    direction = preconditioned + direction * ratio.asDiagonal();
    rz = next;
    if (options.predict_at > 0 && result.iterations % options.predict_at == 0 && worst > options.tolerance) {
      const double needed =
          worst < 1 ? static_cast<double>(result.iterations) * std::log(options.tolerance) / std::log(worst) : INFINITY;
      if (needed > static_cast<double>(options.max_iterations)) {
        result.stopped = "predicted " + format_number(std::round(needed)) + " iterations at the rate of the first " +
                         std::to_string(result.iterations);
        return result;
      }
    }
  }
  result.converged = true;
  result.solution = solution;
  return result;
}

}  // namespace granmod::dem::detail
