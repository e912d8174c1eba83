#pragma once
// The vibrational density of states D(omega) of a packing over the whole band (SPEC 10, issue
// 42): the eigenvalues omega^2 of its dynamical matrix (modes.hpp), every one (dense) or their
// density by the kernel polynomial method (Chebyshev moments from a stochastic trace, Jackson
// kernel), binned in omega; and omega*, the frequency of the boson peak, where D(omega) /
// omega^2 rises furthest above Debye's low-frequency plateau.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "granmod/dem/rigidity.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::dem {

enum class DensityMethod {
  automatic,          // dense up to 3,000 degrees of freedom, the kernel polynomial method beyond
  dense,              // every eigenvalue (Eigen's dense symmetric solver), O(n^3)
  kernel_polynomial,  // Chebyshev moments of D, O(moments x vectors x non-zeros)
};
std::string to_string(DensityMethod method);

struct DensityOfStatesOptions {
  ConstraintLaw law = ConstraintLaw::no_slip;  // as ModesOptions: the two readings of the network
  DensityMethod method = DensityMethod::automatic;
  std::size_t bins = 100;      // over [0, omega_max]
  std::size_t moments = 1000;  // kernel polynomial: Chebyshev moments (resolution ~ pi band / moments in omega^2)
  std::size_t vectors = 16;    // kernel polynomial: random +-1 vectors of the stochastic trace
  std::uint64_t seed = 1;      // of those vectors
  int threads = 1;             // OpenMP threads of the kernel polynomial method's products
  /// no_slip: the tangential forces turning with their contacts, as ModesOptions.
  bool tangential_turning = false;
  /// kpm: a shift sigma (rad^2/s^2, <= 0) at which D - sigma I is known to be positive definite,
  /// e.g. the modes' Lanczos shift (ModesReport::shift, same law and turning); 0: found here by
  /// trial factorisations.
  double proven_lower_bound = 0.0;
};

struct DensityOfStates {
  ConstraintLaw law;
  std::string method;
  std::size_t degrees_of_freedom = 0;  // of the backbone, the three translations among them
  double omega_max = 0.0;              // the last bin's edge, rad/s: sqrt of a bound on the largest omega^2
  std::vector<double> omega;           // bin centres, rad/s
  /// D(omega), s/rad: the fraction of all modes per unit omega, so that its sum times the bin
  /// width is the fraction with omega^2 >= 0.
  std::vector<double> density;
  std::vector<double> density_over_omega2;  // D / omega^2, s^3/rad^3
  /// Dense only: the fraction of modes with omega^2 below -1e-9 of the mean diagonal (the kernel
  /// polynomial method's resolution is far coarser than they are deep); -1 otherwise.
  double negative_fraction = -1.0;
  /// The kernel polynomial method's resolution in omega, rad/s: pi sqrt(h / 2) / moments, h half
  /// the band in omega^2 (the Jackson kernel's width pi / moments in arccos, which an expansion
  /// whose lower edge sits at the spectrum's makes uniform in omega), or sqrt(-lower_edge) where
  /// that is coarser; the bin width for dense.
  double omega_resolution = 0.0;
  /// The maximum of D / omega^2 over the bins clear of the zero modes (the first bin; for the
  /// kernel polynomial method those within 5 omega_resolution), placed within its bin by a
  /// parabola, rad/s; NaN where that maximum is the first such bin (unresolved) or the last.
  double omega_star = 0.0;
  std::size_t matrix_products = 0;  // kernel polynomial: products of D with a block of vectors
  /// kernel polynomial: the expansion's lower edge, rad^2/s^2, a proven lower bound on the
  /// spectrum, and the trial factorisations that found it (0 where it was given).
  double lower_edge = 0.0;
  std::size_t factorisations = 0;
  double seconds = 0.0;
};

/// Throws granmod::InvalidArgument when no contact joins two non-rattlers, or for bins outside
/// [2, 10^5], moments outside [10, 10^6] or vectors outside [1, 10^4].
DensityOfStates density_of_states(const Scene& scene, const DensityOfStatesOptions& options = {});

}  // namespace granmod::dem
