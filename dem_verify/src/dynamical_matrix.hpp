#pragma once
// The dynamical matrix of a linearised network (SPEC 10): M^(-1/2) (K0 - G) M^(-1/2) on the
// backbone's degrees of freedom, every one kept, for the modes and the density of states.
// Private to dem_verify.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "linear_network.hpp"

namespace granmod::dem::detail {

// The backbone's degrees of freedom, every one kept (the translations are projected out of
// the eigenproblem, not held), with M^(-1/2) for each: m for u, (2/5) m R^2 for theta.
struct MassWeighting {
  std::vector<std::int64_t> first;  // per particle: its u_x, or -1 for a rattler
  int per_particle = 6;
  Eigen::VectorXd inverse_sqrt_mass;
  Eigen::MatrixXd translations;  // n x 3, orthonormal: the cell's rigid translations, mass-weighted
};

MassWeighting mass_weighting(const Network& network, double density);

// The dynamical matrix and Gershgorin's bounds on its spectrum: below by its prestress part
// (D >= -G' >= -prestress_bound, so D - sigma I is positive definite for any sigma below it),
// above by its largest absolute row sum.
struct DynamicalMatrix {
  Eigen::SparseMatrix<double> d;
  double prestress_bound = 0.0;
  double row_sum_bound = 0.0;
};

DynamicalMatrix dynamical_matrix(const Network& network, const MassWeighting& w);

// A shift sigma just below D's lowest eigenvalue, in the units of `safe` (<= 0, a shift known to
// lie below the spectrum, Gershgorin's): `factorises(sigma)` is a Cholesky factorisation of
// D - sigma I, which exists only where that is positive definite, so every sigma it accepts is
// a proven lower bound. Steps of 8 from safe / 64: up while it fails, down (four at most) while
// it succeeds; `lowest_at_most(sigma)`, where given, is an upper bound on the lowest eigenvalue
// from the factor at sigma, the last accepted, and a step down is not tried where it lies
// below that step. Throws granmod::InvalidArgument, its text beginning with `caller`, where
// even `safe` fails.
double shift_below_spectrum(const std::function<bool(double)>& factorises, double safe, const std::string& caller,
                            const std::function<double(double)>& lowest_at_most = {});

// shift_below_spectrum with a CHOLMOD factor of its own (nested dissection), in rad^2/s^2,
// trying `close_enough` (< 0, a bound no closer one would improve on) first; `factorisations`
// counts the numeric factorisations tried.
double lower_bound_by_factorisation(const DynamicalMatrix& m, double close_enough, std::size_t& factorisations);

}  // namespace granmod::dem::detail
