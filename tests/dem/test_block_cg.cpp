// The lockstep conjugate gradients of the automatic linear response (dem_verify/src/block_cg.hpp)
// against a dense solve, and the three ways they give up.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <random>

#include "block_cg.hpp"

using namespace granmod::dem::detail;

namespace {

// A sparse symmetric positive definite matrix: a random graph's Laplacian plus the identity
// times `shift`, each node joined to a few others.
Eigen::SparseMatrix<double, Eigen::RowMajor> laplacian(int n, double shift, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    entries.emplace_back(i, i, shift);
    for (int k = 0; k < 3; ++k) {
      const int j = static_cast<int>(random() % static_cast<std::uint64_t>(n));
      if (j == i) continue;
      const double w = 1.0 + static_cast<double>(random() % 100) / 50.0;
      entries.emplace_back(i, i, w);
      entries.emplace_back(j, j, w);
      entries.emplace_back(i, j, -w);
      entries.emplace_back(j, i, -w);
    }
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> k(n, n);
  k.setFromTriplets(entries.begin(), entries.end());
  return k;
}

}  // namespace

TEST_CASE("six loads in lockstep give the dense solution to their tolerance", "[dem][linear]") {
  const auto k = laplacian(200, 0.1, 1);
  const Eigen::MatrixXd loads = Eigen::MatrixXd::Random(200, 6);
  BlockCgOptions options;
  options.tolerance = 1e-12;
  const BlockCgResult solved = block_conjugate_gradient(block_sparse(k, 1), loads, options);
  REQUIRE(solved.converged);
  const Eigen::MatrixXd exact = Eigen::MatrixXd(k).ldlt().solve(loads);
  CHECK((solved.solution - exact).norm() / exact.norm() < 1e-9);
  CHECK(solved.iterations > 5);
  CHECK(solved.iterations < 200);
}

TEST_CASE("conjugate gradients give up on indefinite, stalling and negative-diagonal systems", "[dem][linear]") {
  const Eigen::MatrixXd loads = Eigen::MatrixXd::Ones(2, 6);
  Eigen::SparseMatrix<double, Eigen::RowMajor> indefinite(2, 2);  // eigenvalues 3 and -1
  indefinite.insert(0, 0) = 1, indefinite.insert(0, 1) = 2, indefinite.insert(1, 0) = 2, indefinite.insert(1, 1) = 1;
  Eigen::MatrixXd swing(2, 6);
  swing << 1, 1, 1, 1, 1, 1, -1, -1, -1, -1, -1, -1;  // along the negative eigenvector (1, -1)
  BlockCgResult result = block_conjugate_gradient(block_sparse(indefinite, 1), swing, {});
  CHECK_FALSE(result.converged);
  CHECK_THAT(result.stopped, Catch::Matchers::Contains("not positive along a search direction"));
  Eigen::SparseMatrix<double, Eigen::RowMajor> negative(2, 2);
  negative.insert(0, 0) = 1, negative.insert(1, 1) = -1;
  result = block_conjugate_gradient(block_sparse(negative, 1), loads, {});
  CHECK_THAT(result.stopped, Catch::Matchers::Contains("diagonal entry"));
  // A nearly singular Laplacian converges slowly: with a small cap, the prediction gives up
  // before the cap would.
  BlockCgOptions capped;
  capped.max_iterations = 40;
  capped.predict_at = 10;
  capped.tolerance = 1e-12;
  result =
      block_conjugate_gradient(block_sparse(laplacian(2000, 1e-6, 2), 1), Eigen::MatrixXd::Random(2000, 6), capped);
  CHECK_FALSE(result.converged);
  CHECK_THAT(result.stopped, Catch::Matchers::StartsWith("predicted"));
  CHECK(result.iterations < 40);
}

TEST_CASE("a matrix in blocks multiplies as the matrix, and solves as it in any block size", "[dem][linear]") {
  // 3 x 4 x 5 rows: whole blocks of 3 and 6 (and 1).
  const auto k = laplacian(60, 0.5, 3);
  const Eigen::MatrixXd dense(k);
  const LoadBlock x = LoadBlock::Random(60, 6);
  for (const int size : {1, 3, 6}) {
    const BlockSparseMatrix blocks = block_sparse(k, size);
    CHECK(blocks.rows() == 60);
    CHECK((blocks.diagonal() - dense.diagonal()).cwiseAbs().maxCoeff() == 0.0);
    LoadBlock product(60, 6), again(60, 6);
    blocks.multiply(x, product, 1);
    blocks.multiply(x, again, 2);
    CHECK((product - dense * x).cwiseAbs().maxCoeff() <= 1e-12 * (dense * x).cwiseAbs().maxCoeff());
    CHECK(product == again);  // each row's sum in one order, whatever the threads
  }
  CHECK_THROWS_WITH(block_sparse(k, 7), Catch::Matchers::Contains("whole blocks"));
  BlockCgOptions options;
  options.tolerance = 1e-12;
  const Eigen::MatrixXd loads = Eigen::MatrixXd::Random(60, 6);
  const Eigen::MatrixXd exact = dense.ldlt().solve(loads);
  BlockCgOptions one_thread = options, two_threads = options;
  one_thread.threads = 1, two_threads.threads = 2;
  const BlockCgResult a = block_conjugate_gradient(block_sparse(k, 6), loads, one_thread);
  const BlockCgResult b = block_conjugate_gradient(block_sparse(k, 6), loads, two_threads);
  REQUIRE(a.converged);
  CHECK((a.solution - exact).norm() / exact.norm() < 1e-9);
  CHECK(a.solution == b.solution);
}
