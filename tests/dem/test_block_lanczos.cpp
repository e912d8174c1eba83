// The modes' block Lanczos (dem_verify/src/block_lanczos.hpp) on operators whose eigenpairs are
// known in closed form: a diagonal one, with a multiple largest eigenvalue that a
// single-vector Krylov space cannot resolve, and its stops.
#include <Eigen/Dense>
#include <algorithm>
#include <catch2/catch.hpp>
#include <functional>
#include <vector>

#include "block_lanczos.hpp"
#include "granmod/base/errors.hpp"

using namespace granmod::dem::detail;

namespace {

// 1 / (1 + i / 10) down the diagonal, three entries (7, 25, 50) replaced by one value 2: a
// triple eigenvalue above a slowly decaying tail.
Eigen::VectorXd diagonal(Eigen::Index n) {
  Eigen::VectorXd a(n);
  for (Eigen::Index i = 0; i < n; ++i) a[i] = 1.0 / (1.0 + static_cast<double>(i) / 10.0);
  a[7] = a[25] = a[50] = 2.0;
  return a;
}

BlockLanczos::Apply times(const Eigen::VectorXd& a) {
  return [a](const Eigen::MatrixXd& x) -> Eigen::MatrixXd { return a.asDiagonal() * x; };
}

}  // namespace

TEST_CASE("block Lanczos finds every copy of a multiple eigenvalue and the values below it", "[dem][modes]") {
  const Eigen::Index n = 300, wanted = 6;
  const Eigen::VectorXd a = diagonal(n);
  std::vector<double> sorted(a.data(), a.data() + n);
  std::sort(sorted.rbegin(), sorted.rend());
  BlockLanczos lanczos(times(a), Eigen::MatrixXd::Random(n, 4), 200);
  BlockLanczos::Ritz ritz;
  for (;;) {
    REQUIRE(lanczos.extend());
    if (lanczos.multiplied() < wanted) continue;
    ritz = lanczos.ritz(wanted);
    if ((ritz.residuals.array() <= 1e-10 * ritz.values.array()).all()) break;
  }
  CHECK(lanczos.applications() == static_cast<std::size_t>(lanczos.multiplied()));
  for (Eigen::Index k = 0; k < wanted; ++k) CHECK(ritz.values[k] == Approx(sorted[k]).epsilon(1e-12));
  const Eigen::MatrixXd y = lanczos.vectors(ritz);
  CHECK((y.transpose() * y - Eigen::MatrixXd::Identity(wanted, wanted)).cwiseAbs().maxCoeff() < 1e-12);
  for (Eigen::Index k = 0; k < wanted; ++k) {
    // The residual it reports is the true one, |A y - theta y|, to round-off.
    const double residual = (a.asDiagonal() * y.col(k) - ritz.values[k] * y.col(k)).norm();
    CHECK(residual <= ritz.residuals[k] + 1e-12);
  }
  // The triple eigenvalue's three copies span the three unit vectors it sits on.
  const Eigen::MatrixXd top = y.leftCols(3);
  for (const Eigen::Index i : {7, 25, 50}) CHECK(top.row(i).norm() == Approx(1.0).epsilon(1e-10));
}

TEST_CASE("block Lanczos stops where the basis is full or the space is invariant", "[dem][modes]") {
  const Eigen::Index n = 60;
  const Eigen::VectorXd a = diagonal(n);
  BlockLanczos full(times(a), Eigen::MatrixXd::Random(n, 5), 20);
  int steps = 0;
  while (full.extend()) ++steps;
  CHECK(steps == 3);  // 5 vectors and 3 blocks more make 20
  CHECK(full.multiplied() == 15);
  // Started on eigenvectors, the Krylov space is theirs: the next block has no new direction,
  // and the start's Ritz pairs are those eigenpairs, their residuals 0.
  Eigen::MatrixXd eigenvectors = Eigen::MatrixXd::Zero(n, 3);
  eigenvectors(2, 0) = eigenvectors(9, 1) = eigenvectors(30, 2) = 1.0;
  BlockLanczos invariant(times(a), eigenvectors, 30);
  CHECK_FALSE(invariant.extend());
  CHECK_FALSE(invariant.extend());
  CHECK(invariant.multiplied() == 3);
  CHECK(invariant.applications() == 3);
  const BlockLanczos::Ritz exact = invariant.ritz(3);
  CHECK(exact.values[0] == Approx(a[2]).epsilon(1e-14));
  CHECK(exact.values[1] == Approx(a[9]).epsilon(1e-14));
  CHECK(exact.values[2] == Approx(a[30]).epsilon(1e-14));
  CHECK(exact.residuals.maxCoeff() < 1e-14);
  CHECK_THROWS_AS(BlockLanczos(times(a), Eigen::MatrixXd::Random(n, 5), 9), granmod::InvalidArgument);
  CHECK_THROWS_AS(BlockLanczos(times(a), Eigen::MatrixXd::Zero(n, 2), 10), granmod::InvalidArgument);
}

TEST_CASE("block Lanczos restarted thick within a small basis finds the same eigenpairs", "[dem][modes]") {
  const Eigen::Index n = 300, wanted = 6, most = 40;
  const Eigen::VectorXd a = diagonal(n);
  std::vector<double> sorted(a.data(), a.data() + n);
  std::sort(sorted.rbegin(), sorted.rend());
  BlockLanczos lanczos(times(a), Eigen::MatrixXd::Random(n, 4), most);
  CHECK_THROWS_AS(lanczos.restart(6), granmod::InvalidArgument);  // not full yet
  int restarts = 0;
  BlockLanczos::Ritz ritz;
  for (;;) {
    if (!lanczos.extend()) {
      REQUIRE(lanczos.full());
      REQUIRE(restarts < 100);
      CHECK_THROWS_AS(lanczos.restart(lanczos.multiplied()), granmod::InvalidArgument);  // no room left
      const Eigen::Index keep = wanted + (lanczos.multiplied() - wanted) / 2;
      const BlockLanczos::Ritz before = lanczos.ritz(keep);
      lanczos.restart(keep);
      ++restarts;
      // The kept Ritz pairs are the new basis's own: the same values, and residuals that are
      // the true |A y - theta y| of the vectors kept.
      const BlockLanczos::Ritz after = lanczos.ritz(keep);
      CHECK(lanczos.multiplied() == keep);
      CHECK((after.values - before.values).cwiseAbs().maxCoeff() < 1e-13);
      const Eigen::MatrixXd y = lanczos.vectors(after);
      CHECK((y.transpose() * y - Eigen::MatrixXd::Identity(keep, keep)).cwiseAbs().maxCoeff() < 1e-12);
      for (Eigen::Index k = 0; k < keep; ++k) {
        const double residual = (a.asDiagonal() * y.col(k) - after.values[k] * y.col(k)).norm();
        CHECK(residual == Approx(after.residuals[k]).margin(1e-12));
      }
      continue;
    }
    if (lanczos.multiplied() < wanted + 4) continue;
    ritz = lanczos.ritz(wanted);
    if ((ritz.residuals.array() <= 1e-10 * ritz.values.array()).all()) break;
  }
  CHECK(restarts > 0);
  for (Eigen::Index k = 0; k < wanted; ++k) CHECK(ritz.values[k] == Approx(sorted[k]).epsilon(1e-12));
  const Eigen::MatrixXd y = lanczos.vectors(ritz);
  for (Eigen::Index k = 0; k < wanted; ++k)
    CHECK((a.asDiagonal() * y.col(k) - ritz.values[k] * y.col(k)).norm() <= ritz.residuals[k] + 1e-12);
  for (const Eigen::Index i : {7, 25, 50}) CHECK(y.leftCols(3).row(i).norm() == Approx(1.0).epsilon(1e-10));
}
