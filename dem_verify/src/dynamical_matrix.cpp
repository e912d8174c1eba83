#include "dynamical_matrix.hpp"

#include <Eigen/CholmodSupport>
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

DynamicalMatrix dynamical_matrix(const Network& network, const MassWeighting& w) {
  const auto n = w.inverse_sqrt_mass.size();
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd prestress_rows = Eigen::VectorXd::Zero(n);
  const int blocks = network.rotations ? 4 : 2;
  for (const auto& c : network.contacts)
    for (int ai = 0; ai < blocks; ++ai)
      for (int bi = 0; bi < blocks; ++bi) {
        const int a = network.rotations ? ai : 2 * ai, b = network.rotations ? bi : 2 * bi;
        const std::int64_t row0 = w.first[a < 2 ? c.i : c.j] + 3 * (a % 2);
        const std::int64_t col0 = w.first[b < 2 ? c.i : c.j] + 3 * (b % 2);
        // With the tangential turning K is not symmetric: its symmetric part, which sets each
        // simple eigenvalue to first order in the turning (the left and right eigenvectors of a
        // symmetric matrix being one).
        const detail::Matrix3 k = network.turning ? c.symmetric_block(a, b) : c.block(a, b);
        const detail::Matrix3 g = c.prestress_block(a, b);
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s) {
            const double scale = w.inverse_sqrt_mass[row0 + r] * w.inverse_sqrt_mass[col0 + s];
            if (k(r, s) != 0.0)
              entries.emplace_back(static_cast<int>(row0 + r), static_cast<int>(col0 + s), scale * k(r, s));
            prestress_rows[row0 + r] += scale * std::abs(g(r, s));
          }
      }
  DynamicalMatrix m;
  m.d.resize(n, n);
  m.d.setFromTriplets(entries.begin(), entries.end());
  m.prestress_bound = prestress_rows.maxCoeff();
  m.row_sum_bound = Eigen::VectorXd(m.d.cwiseAbs() * Eigen::VectorXd::Ones(m.d.cols())).maxCoeff();
  return m;
}

double shift_below_spectrum(const std::function<bool(double)>& factorises, double safe, const std::string& caller) {
  double sigma = safe / 64;
  if (!factorises(sigma)) {
    for (const double up : {safe / 8, safe})
      if (factorises(up)) return up;
    throw InvalidArgument(caller + ": CHOLMOD could not factorise the shifted dynamical matrix");
  }
  for (int step = 0; step < 4 && factorises(sigma / 8); ++step) sigma /= 8;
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
