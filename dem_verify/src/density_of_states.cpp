#include "granmod/dem/density_of_states.hpp"

#include <omp.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "dynamical_matrix.hpp"
#include "granmod/base/errors.hpp"
#include "linear_network.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {

std::string to_string(DensityMethod method) {
  switch (method) {
    case DensityMethod::automatic:
      return "automatic";
    case DensityMethod::dense:
      return "dense";
    case DensityMethod::kernel_polynomial:
      return "kernel-polynomial";
  }
  return "unknown";
}

namespace {

constexpr std::size_t dense_density_automatic = 3000;

// The fraction of the modes in each bin [lambda_b, lambda_b+1] of omega^2.
using BinMasses = std::vector<double>;

BinMasses dense_masses(const Eigen::SparseMatrix<double>& d, const std::vector<double>& edges, double zero,
                       double& negative_fraction) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(Eigen::MatrixXd(d), Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) throw InvalidArgument("density of states: the dense eigensolver failed");
  const Eigen::VectorXd& values = solver.eigenvalues();
  const double n = static_cast<double>(values.size());
  BinMasses masses(edges.size() - 1, 0.0);
  std::size_t negative = 0;
  for (const double value : values) {
    if (value < -zero) {
      ++negative;
      continue;
    }
    // Round-off on either side of zero (the translations): the first bin.
    const auto bin = std::upper_bound(edges.begin(), edges.end(), std::max(value, 0.0)) - edges.begin() - 1;
    masses[static_cast<std::size_t>(
        std::clamp<std::ptrdiff_t>(bin, 0, static_cast<std::ptrdiff_t>(masses.size()) - 1))] += 1 / n;
  }
  negative_fraction = static_cast<double>(negative) / n;
  return masses;
}

// Chebyshev moments mu_k = tr T_k(X) / n of X = (D - c) / h by a stochastic trace over random
// +-1 vectors, two moments per product: mu_2k = 2 v_k.v_k - mu_0, mu_2k+1 = 2 v_k+1.v_k - mu_1.
std::vector<double> chebyshev_moments(const Eigen::SparseMatrix<double, Eigen::RowMajor>& x,
                                      const DensityOfStatesOptions& options, std::size_t& products) {
  const Eigen::Index n = x.rows(), r = static_cast<Eigen::Index>(options.vectors);
  std::mt19937_64 random(options.seed);
  Eigen::MatrixXd previous(n, r);
  for (Eigen::Index j = 0; j < r; ++j)
    for (Eigen::Index i = 0; i < n; ++i) previous(i, j) = (random() & 1) != 0 ? 1.0 : -1.0;
  const double scale = 1.0 / static_cast<double>(n * r);
  Eigen::MatrixXd current = x * previous;
  products = 1;
  std::vector<double> mu(options.moments, 0.0);
  mu[0] = 1.0;
  mu[1] = scale * previous.cwiseProduct(current).sum();
  for (std::size_t k = 1; 2 * k < options.moments; ++k) {
    mu[2 * k] = 2 * scale * current.squaredNorm() - mu[0];
    if (2 * k + 1 >= options.moments) break;
    Eigen::MatrixXd next = 2 * (x * current) - previous;
    ++products;
    mu[2 * k + 1] = 2 * scale * next.cwiseProduct(current).sum() - mu[1];
    previous = std::move(current);
    current = std::move(next);
  }
  return mu;
}

// The bins' masses from the moments, with the Jackson kernel g_k: the density's integral
// between x_a and x_b is (1/pi) [g_0 mu_0 (t_a - t_b) + 2 sum_k g_k mu_k (sin k t_a - sin k t_b) / k],
// t = arccos x: exact for the kernel's density, no sampling of it.
BinMasses kernel_polynomial_masses(const std::vector<double>& mu, const std::vector<double>& edges, double centre,
                                   double half_width) {
  const auto m = static_cast<double>(mu.size());
  std::vector<double> weighted(mu.size());
  for (std::size_t k = 0; k < mu.size(); ++k) {
    const double q = std::numbers::pi / (m + 1), kk = static_cast<double>(k);
    weighted[k] = mu[k] * ((m - kk + 1) * std::cos(q * kk) + std::sin(q * kk) / std::tan(q)) / (m + 1);
  }
  auto primitive = [&](double lambda) {
    const double t = std::acos(std::clamp((lambda - centre) / half_width, -1.0, 1.0));
    double sum = -weighted[0] * t;
    for (std::size_t k = 1; k < mu.size(); ++k)
      sum -= 2 * weighted[k] * std::sin(static_cast<double>(k) * t) / static_cast<double>(k);
    return sum / std::numbers::pi;
  };
  BinMasses masses(edges.size() - 1);
  double below = primitive(edges.front());
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    const double above = primitive(edges[b + 1]);
    masses[b] = above - below;
    below = above;
  }
  return masses;
}

// omega*, the maximum of D / omega^2 over the bins clear of the zero modes (the translations and
// the mechanisms, at omega = 0: the first bin, and for the kernel polynomial method the bins
// within five of its resolutions, its kernel's width about 0), placed by the parabola through
// the largest bin and its two neighbours. NaN where the largest is the first of those bins
// (D / omega^2 still rising below what is resolved) or the last.
double boson_peak(const DensityOfStates& dos, double clear_of_zero) {
  const std::vector<double>& y = dos.density_over_omega2;
  std::size_t first = 1;
  while (first < y.size() && dos.omega[first] < clear_of_zero) ++first;
  if (first + 2 > y.size()) return std::numeric_limits<double>::quiet_NaN();
  std::size_t best = first;
  for (std::size_t b = first + 1; b < y.size(); ++b)
    if (y[b] > y[best]) best = b;
  if (best == first || best + 1 == y.size()) return std::numeric_limits<double>::quiet_NaN();
  const double left = y[best - 1], middle = y[best], right = y[best + 1];
  const double offset = 0.5 * (left - right) / (left - 2 * middle + right);  // in bins, within 1/2
  return dos.omega[best] + offset * (dos.omega[1] - dos.omega[0]);
}

// The Jackson kernel's width in omega near an expansion's lower edge that sits at the
// spectrum's: pi / moments in arccos x is pi sqrt(h / 2) / moments there, h the expansion's half
// width in omega^2.
double kernel_width_in_omega(double half_width, std::size_t moments) {
  return std::numbers::pi * std::sqrt(half_width / 2) / static_cast<double>(moments);
}

void require_valid(const DensityOfStatesOptions& o) {
  if (o.bins < 2 || o.bins > 100'000) throw InvalidArgument("density of states: bins must be in [2, 1e5]");
  if (o.moments < 10 || o.moments > 1'000'000) throw InvalidArgument("density of states: moments must be in [10, 1e6]");
  if (o.vectors < 1 || o.vectors > 10'000) throw InvalidArgument("density of states: vectors must be in [1, 1e4]");
}

}  // namespace

DensityOfStates density_of_states(const Scene& scene, const DensityOfStatesOptions& options) {
  const auto start = Clock::now();
  require_valid(options);
  const detail::Network network =
      detail::linearise(scene, options.law == ConstraintLaw::no_slip, options.tangential_turning);
  const detail::MassWeighting w = detail::mass_weighting(network, scene.material.density);
  const detail::DynamicalMatrix m = detail::dynamical_matrix(network, w);
  DensityOfStates dos;
  dos.law = options.law;
  dos.degrees_of_freedom = static_cast<std::size_t>(m.d.rows());
  const double highest = m.row_sum_bound;  // Gershgorin's bound
  dos.omega_max = std::sqrt(highest);
  const double width = dos.omega_max / static_cast<double>(options.bins);
  std::vector<double> edges(options.bins + 1);
  for (std::size_t b = 0; b <= options.bins; ++b) edges[b] = std::pow(width * static_cast<double>(b), 2);
  const bool dense = options.method == DensityMethod::dense ||
                     (options.method == DensityMethod::automatic && dos.degrees_of_freedom <= dense_density_automatic);
  BinMasses masses;
  if (dense) {
    dos.method = "dense (every eigenvalue, Eigen SelfAdjointEigenSolver)";
    masses = dense_masses(m.d, edges, 1e-9 * m.d.diagonal().mean(), dos.negative_fraction);
    dos.omega_resolution = width;
  } else {
    dos.method = "kernel polynomial (" + std::to_string(options.moments) + " Chebyshev moments, " +
                 std::to_string(options.vectors) + " random vectors, Jackson kernel)";
    // The lower edge a proven bound just below the spectrum (Gershgorin's is far below it), so
    // that the low end is resolved as finely as the rest, where an edge below 0 by b blurs it up
    // to about sqrt(b). One within (kernel width / 4)^2 of 0 is as good as any: tried first.
    const double kernel_width = kernel_width_in_omega(highest / 2, options.moments);
    dos.lower_edge = options.proven_lower_bound < 0
                         ? options.proven_lower_bound
                         : detail::lower_bound_by_factorisation(m, -std::pow(kernel_width / 4, 2), dos.factorisations);
    const double centre = 0.5 * (highest + dos.lower_edge), half_width = 0.5 * (highest - dos.lower_edge) * (1 + 1e-9);
    Eigen::SparseMatrix<double> identity(m.d.rows(), m.d.cols());
    identity.setIdentity();
    const Eigen::SparseMatrix<double, Eigen::RowMajor> x = (m.d - centre * identity) / half_width;
    const int threads_before = omp_get_max_threads();
    omp_set_num_threads(std::max(1, options.threads));
    const auto mu = chebyshev_moments(x, options, dos.matrix_products);
    omp_set_num_threads(threads_before);
    masses = kernel_polynomial_masses(mu, edges, centre, half_width);
    dos.omega_resolution = std::max(kernel_width_in_omega(half_width, options.moments), std::sqrt(-dos.lower_edge));
  }
  for (std::size_t b = 0; b < options.bins; ++b) {
    const double omega = width * (static_cast<double>(b) + 0.5);
    dos.omega.push_back(omega);
    dos.density.push_back(masses[b] / width);
    dos.density_over_omega2.push_back(masses[b] / width / (omega * omega));
  }
  dos.omega_star = boson_peak(dos, dense ? 0.0 : 5 * dos.omega_resolution);
  dos.seconds = seconds_since(start);
  return dos;
}

}  // namespace granmod::dem
