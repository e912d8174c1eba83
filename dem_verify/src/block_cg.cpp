#include "block_cg.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <omp.h>

#include "granmod/base/errors.hpp"
#include "granmod/dem/lanes.hpp"

namespace granmod::dem::detail {
namespace {

constexpr Eigen::Index block_columns = 6;
using Block = LoadBlock;
using Columns = Eigen::Matrix<double, block_columns, 1>;

// Plain loops over the six columns (contiguous), which the compiler vectorises in each of the
// kernel's versions (lanes.hpp) without changing any sum's order: the same bits in each.
template <int Size>
GRANMOD_KERNEL_CLONES void multiply_blocks(const BlockSparseMatrix& k, const Block& in, Block& out, int threads) {
  constexpr int columns = block_columns;
  const auto block_rows = static_cast<Eigen::Index>(k.outer.size() - 1);
  const double* values = k.values.data();
  const double* source = in.data();
  double* target = out.data();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (Eigen::Index row = 0; row < block_rows; ++row) {
    double sum[Size][columns] = {};
    for (int at = k.outer[static_cast<std::size_t>(row)]; at < k.outer[static_cast<std::size_t>(row) + 1]; ++at) {
      const double* piece = values + static_cast<std::ptrdiff_t>(at) * Size * Size;
      const double* x = source + static_cast<std::ptrdiff_t>(k.inner[static_cast<std::size_t>(at)]) * Size * columns;
      for (int r = 0; r < Size; ++r)
        for (int s = 0; s < Size; ++s) {
          const double value = piece[r * Size + s];
          for (int c = 0; c < columns; ++c) sum[r][c] += value * x[s * columns + c];
        }
    }
    for (int r = 0; r < Size; ++r)
      for (int c = 0; c < columns; ++c) target[(row * Size + r) * columns + c] = sum[r][c];
  }
}

// Rows per piece of the sums below: each piece's sum in one order, then the pieces' in order,
// so r.r and r.z do not depend on the number of threads.
constexpr Eigen::Index rows_per_piece = 2048;

// One pass over the rows: x += a p, r -= a K p, z = D^-1 r (into `product`, which the next
// product overwrites), and the sums r.r and r.z.
GRANMOD_KERNEL_CLONES void step_rows(const Columns& step, const Eigen::VectorXd& inverse_diagonal,
                                     const Block& direction, Block& product, Block& solution, Block& residual,
                                     Columns& squares, Columns& next, int threads) {
  constexpr int columns = block_columns;
  const Eigen::Index n = residual.rows(), pieces = (n + rows_per_piece - 1) / rows_per_piece;
  std::vector<double> sums(static_cast<std::size_t>(pieces) * 2 * columns, 0.0);
  const double* p = direction.data();
  double *kp = product.data(), *x = solution.data(), *r = residual.data();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (Eigen::Index piece = 0; piece < pieces; ++piece) {
    double sum_squares[columns] = {}, sum_next[columns] = {};
    for (Eigen::Index row = piece * rows_per_piece; row < std::min(n, (piece + 1) * rows_per_piece); ++row) {
      const double inverse = inverse_diagonal[row];
      for (int j = 0; j < columns; ++j) {
        const Eigen::Index at = row * columns + j;
        x[at] += step[j] * p[at];
        r[at] -= step[j] * kp[at];
        kp[at] = inverse * r[at];
        sum_squares[j] += r[at] * r[at];
        sum_next[j] += r[at] * kp[at];
      }
    }
    double* out = sums.data() + piece * 2 * columns;
    for (int j = 0; j < columns; ++j) out[j] = sum_squares[j], out[columns + j] = sum_next[j];
  }
  squares.setZero(), next.setZero();
  for (Eigen::Index piece = 0; piece < pieces; ++piece)
    for (int j = 0; j < columns; ++j) {
      squares[j] += sums[static_cast<std::size_t>(piece * 2 * columns + j)];
      next[j] += sums[static_cast<std::size_t>(piece * 2 * columns + columns + j)];
    }
}

// p = z + beta p; a converged column's direction is zero: it takes no more steps.
GRANMOD_KERNEL_CLONES void next_directions(const Columns& active, const Columns& beta, const Block& z, Block& direction,
                                           int threads) {
  constexpr int columns = block_columns;
  const double* from = z.data();
  double* p = direction.data();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (Eigen::Index row = 0; row < direction.rows(); ++row)
    for (int j = 0; j < columns; ++j) {
      const Eigen::Index at = row * columns + j;
      p[at] = active[j] * (from[at] + beta[j] * p[at]);
    }
}

// Column sums of a .* b, in one order.
Columns column_dots(const Block& a, const Block& b) { return a.cwiseProduct(b).colwise().sum().transpose(); }

}  // namespace

Eigen::VectorXd BlockSparseMatrix::diagonal() const {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(rows());
  for (std::size_t row = 0; row + 1 < outer.size(); ++row)
    for (int at = outer[row]; at < outer[row + 1]; ++at) {
      if (inner[static_cast<std::size_t>(at)] != static_cast<int>(row)) continue;
      for (int r = 0; r < block; ++r)
        d[static_cast<Eigen::Index>(row) * block + r] =
            values[static_cast<std::size_t>(at * block * block + r * block + r)];
    }
  return d;
}

void BlockSparseMatrix::multiply(const LoadBlock& in, LoadBlock& out, int threads) const {
  if (threads <= 0) threads = omp_get_max_threads();
  switch (block) {
    case 1:
      return multiply_blocks<1>(*this, in, out, threads);
    case 3:
      return multiply_blocks<3>(*this, in, out, threads);
    case 6:
      return multiply_blocks<6>(*this, in, out, threads);
    default:
      throw InvalidArgument("block sparse matrix: blocks of 1, 3 or 6 rows");
  }
}

BlockSparseMatrix block_sparse(const Eigen::SparseMatrix<double, Eigen::RowMajor>& k, int block) {
  if (block < 1 || k.rows() != k.cols() || k.rows() % block != 0)
    throw InvalidArgument("block sparse matrix: square, in whole blocks");
  BlockSparseMatrix m;
  m.block = block;
  const Eigen::Index block_rows = k.rows() / block;
  const auto size = static_cast<std::size_t>(block * block);
  for (Eigen::Index row = 0; row < block_rows; ++row) {
    std::vector<int> columns;  // the block columns this block row touches, in order
    for (int r = 0; r < block; ++r)
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(k, row * block + r); it; ++it)
        columns.push_back(static_cast<int>(it.col() / block));
    std::sort(columns.begin(), columns.end());
    columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
    const std::size_t first = m.values.size();
    m.values.resize(first + columns.size() * size, 0.0);
    for (int r = 0; r < block; ++r)
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(k, row * block + r); it; ++it) {
        const auto piece = std::lower_bound(columns.begin(), columns.end(), it.col() / block) - columns.begin();
        m.values[first + static_cast<std::size_t>(piece) * size +
                 static_cast<std::size_t>(r * block + it.col() % block)] = it.value();
      }
    m.inner.insert(m.inner.end(), columns.begin(), columns.end());
    m.outer.push_back(static_cast<int>(m.inner.size()));
  }
  return m;
}

BlockCgResult block_conjugate_gradient(const BlockSparseMatrix& k, const Eigen::MatrixXd& loads,
                                       const BlockCgOptions& options) {
  BlockCgResult result;
  if (loads.cols() != block_columns) throw InvalidArgument("conjugate gradients: six loads expected");
  const Eigen::Index n = loads.rows(), columns = block_columns;
  if (n != k.rows()) throw InvalidArgument("conjugate gradients: the loads' rows are not the matrix's");
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  const Eigen::VectorXd diagonal = k.diagonal();
  if (!(diagonal.minCoeff() > 0)) {
    result.stopped = "a diagonal entry of K is not positive";
    return result;
  }
  const Eigen::VectorXd inverse_diagonal = diagonal.cwiseInverse();
  Block product(n, columns);
  Block residual = loads;
  Block solution = Block::Zero(n, columns);
  Block direction = inverse_diagonal.asDiagonal() * residual;
  Columns rz = column_dots(residual, direction);
  const Columns load_norms = column_dots(residual, residual).cwiseSqrt();
  Columns active;  // 1 for a column still iterating, 0 once it has converged
  for (Eigen::Index j = 0; j < columns; ++j) active[j] = load_norms[j] == 0 ? 0.0 : 1.0;
  while (active.sum() > 0) {
    if (result.iterations >= options.max_iterations) {
      result.stopped = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
      return result;
    }
    k.multiply(direction, product, threads);
    ++result.iterations;
    const Columns curvature = column_dots(direction, product);
    Columns step = Columns::Zero();
    for (Eigen::Index j = 0; j < columns; ++j) {
      if (active[j] == 0) continue;
      if (options.positive_curvature ? !(curvature[j] > 0) : !(curvature[j] != 0)) {
        result.stopped = "K is not positive along a search direction";
        return result;
      }
      step[j] = rz[j] / curvature[j];
    }
    Columns squares = Columns::Zero(), next = Columns::Zero();
    step_rows(step, inverse_diagonal, direction, product, solution, residual, squares, next, threads);
    double worst = 0.0;
    Columns ratio = Columns::Zero();
    for (Eigen::Index j = 0; j < columns; ++j) {
      if (active[j] == 0) continue;
      const double relative = std::sqrt(squares[j]) / load_norms[j];
      worst = std::max(worst, relative);
      if (relative <= options.tolerance) active[j] = 0;
      ratio[j] = active[j] * next[j] / rz[j];
    }
    next_directions(active, ratio, product, direction, threads);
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
  result.solution = std::move(solution);
  return result;
}

}  // namespace granmod::dem::detail
