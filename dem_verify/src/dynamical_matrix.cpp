#include "dynamical_matrix.hpp"

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "granmod/base/errors.hpp"

namespace granmod::dem::detail {

MassWeighting mass_weighting(const Network& network, double density) {
  MassWeighting w;
  w.per_particle = network.rotations ? 6 : 3;
  w.first.assign(network.particles(), -1);
  std::int64_t count = 0;
  for (std::size_t p = 0; p < network.particles(); ++p)
    if (!network.rattler[p]) {
      w.first[p] = count;
      count += w.per_particle;
    }
  w.inverse_sqrt_mass.resize(count);
  w.translations = Eigen::MatrixXd::Zero(count, 3);
  double total = 0.0;
  for (std::size_t p = 0; p < network.particles(); ++p) {
    if (w.first[p] < 0) continue;
    const double r = network.radius[p];
    const double mass = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double inertia = 0.4 * mass * r * r;  // a solid sphere's, about any axis
    for (int k = 0; k < w.per_particle; ++k)
      w.inverse_sqrt_mass[w.first[p] + k] = 1 / std::sqrt(k < 3 ? mass : inertia);
    for (int a = 0; a < 3; ++a) w.translations(w.first[p] + a, a) = std::sqrt(mass);
    total += mass;
  }
  w.translations /= std::sqrt(total);
  return w;
}

namespace {

// D's pattern in compressed columns: each backbone particle's columns hold one block of rows
// per particle it touches and itself, ascending (the particles' degrees of freedom are in their
// order). `neighbours[p]`: those particles, sorted.
struct BlockPattern {
  int per_particle;
  std::vector<std::vector<std::uint32_t>> neighbours;
  std::vector<std::int64_t> column_start;  // per particle: the offset of its first column's block
  std::int64_t nonzeros = 0;

  BlockPattern(const Network& network, const MassWeighting& w)
      : per_particle(w.per_particle), neighbours(network.particles()) {
    for (std::size_t p = 0; p < network.particles(); ++p)
      if (w.first[p] >= 0) neighbours[p].push_back(static_cast<std::uint32_t>(p));
    for (const auto& c : network.contacts) {
      neighbours[c.i].push_back(c.j);
      neighbours[c.j].push_back(c.i);
    }
    column_start.assign(network.particles(), 0);
    for (std::size_t p = 0; p < network.particles(); ++p) {
      auto& list = neighbours[p];
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
      column_start[p] = nonzeros;
      nonzeros += static_cast<std::int64_t>(list.size()) * per_particle * per_particle;
    }
  }
  // The rows of column particle `column`'s columns.
  std::int64_t height(std::uint32_t column) const {
    return static_cast<std::int64_t>(neighbours[column].size()) * per_particle;
  }
  // The offset of row particle `row`'s block in column particle `column`'s first column.
  std::int64_t row_offset(std::uint32_t column, std::uint32_t row) const {
    const auto& list = neighbours[column];
    return static_cast<std::int64_t>(std::lower_bound(list.begin(), list.end(), row) - list.begin()) * per_particle;
  }
};

}  // namespace

// Assembled into its compressed columns straight from the contacts' blocks (through triplets,
// sorting 3.2 million entries took 0.38 s at 10,000 spheres, as long as the factor's analysis).
DynamicalMatrix dynamical_matrix(const Network& network, const MassWeighting& w) {
  const auto n = w.inverse_sqrt_mass.size();
  const int per = w.per_particle;
  const BlockPattern pattern(network, w);
  DynamicalMatrix m;
  m.d.resize(n, n);
  const std::int64_t nonzeros = pattern.nonzeros;
  m.d.resizeNonZeros(nonzeros);
  auto* outer = m.d.outerIndexPtr();
  auto* inner = m.d.innerIndexPtr();
  double* value = m.d.valuePtr();
  std::fill(value, value + nonzeros, 0.0);
  for (std::size_t p = 0; p < network.particles(); ++p) {
    if (w.first[p] < 0) continue;
    const auto& list = pattern.neighbours[p];
    const std::int64_t height = pattern.height(static_cast<std::uint32_t>(p));
    for (int s = 0; s < per; ++s) {
      const std::int64_t start = pattern.column_start[p] + s * height;
      outer[w.first[p] + s] = static_cast<int>(start);
      for (std::size_t q = 0; q < list.size(); ++q)
        for (int r = 0; r < per; ++r)
          inner[start + static_cast<std::int64_t>(q) * per + r] = static_cast<int>(w.first[list[q]] + r);
    }
  }
  outer[n] = static_cast<int>(nonzeros);
  Eigen::VectorXd prestress_rows = Eigen::VectorXd::Zero(n);
  const int blocks = network.rotations ? 4 : 2;
  for (const auto& c : network.contacts)
    for (int ai = 0; ai < blocks; ++ai)
      for (int bi = 0; bi < blocks; ++bi) {
        const int a = network.rotations ? ai : 2 * ai, b = network.rotations ? bi : 2 * bi;
        const std::uint32_t row_particle = a < 2 ? c.i : c.j, column_particle = b < 2 ? c.i : c.j;
        const std::int64_t row0 = w.first[row_particle] + 3 * (a % 2);
        const std::int64_t col0 = w.first[column_particle] + 3 * (b % 2);
        const std::int64_t height = pattern.height(column_particle);
        const std::int64_t at = pattern.column_start[column_particle] + 3 * (b % 2) * height +
                                pattern.row_offset(column_particle, row_particle) + 3 * (a % 2);
        // With the tangential turning K is not symmetric: its symmetric part, which sets each
        // simple eigenvalue to first order in the turning (the left and right eigenvectors of a
        // symmetric matrix being one).
        const detail::Matrix3 k = network.turning ? c.symmetric_block(a, b) : c.block(a, b);
        const detail::Matrix3 g = c.prestress_block(a, b);
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s) {
            const double scale = w.inverse_sqrt_mass[row0 + r] * w.inverse_sqrt_mass[col0 + s];
            value[at + s * height + r] += scale * k(r, s);
            prestress_rows[row0 + r] += scale * std::abs(g(r, s));
          }
      }
  // The blocks' exact zeros are not entries, as through triplets: kept, the factor's analysis
  // filled from them (2.7 % more non-zeros at 10,000 spheres).
  m.d.prune(0.0);
  m.prestress_bound = prestress_rows.maxCoeff();
  m.row_sum_bound = Eigen::VectorXd(m.d.cwiseAbs() * Eigen::VectorXd::Ones(m.d.cols())).maxCoeff();
  return m;
}

double shift_below_spectrum(const std::function<bool(double)>& factorises, double safe, const std::string& caller,
                            const std::function<double(double)>& lowest_at_most) {
  double sigma = safe / 64;
  if (!factorises(sigma)) {
    for (const double up : {safe / 8, safe})
      if (factorises(up)) return up;
    throw InvalidArgument(caller + ": CHOLMOD could not factorise the shifted dynamical matrix");
  }
  for (int step = 0; step < 4; ++step) {
    // A factorisation at or above the lowest eigenvalue fails, often late (0.9 s of 2.5 at
    // 10,000 spheres): not tried where the bound already says it would.
    if (lowest_at_most && lowest_at_most(sigma) <= sigma / 8) break;
    if (!factorises(sigma / 8)) break;
    sigma /= 8;
  }
  return sigma;
}

double lower_bound_by_factorisation(const DynamicalMatrix& m, double close_enough, std::size_t& factorisations) {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> factor;
  factor.cholmod().print = 0;
  factor.cholmod().nmethods = 1;
  factor.cholmod().method[0].ordering = CHOLMOD_NESDIS;
  factor.analyzePattern(m.d);
  // On the scale of the mean diagonal, as the modes' shift (modes.cpp).
  const double unit = m.d.diagonal().mean();
  const auto factorises = [&](double sigma) {
    factor.setShift(-sigma * unit);
    factor.factorize(m.d);
    ++factorisations;
    return factor.info() == Eigen::Success;
  };
  if (close_enough < 0 && factorises(close_enough / unit)) return close_enough;
  return unit * shift_below_spectrum(factorises, -(1.05 * m.prestress_bound / unit + 1e-6), "density of states");
}

}  // namespace granmod::dem::detail
