#pragma once
// Averaging the Hertz normal stiffness over a contact-force density (SPEC 3, paper eqs. 1-4).
//
// K_N grows as delta^(1/2) ~ P^(1/3), so the mean stiffness of a packing whose mean force is
// Pbar is s * K_N(Pbar), with the stiffness factor s = <P^(1/3)> / <P>^(1/3) = <f^(1/3)> of the
// normalised force f = P / Pbar. Jensen's inequality gives 0 < s <= 1, with s = 1 only when all
// forces are equal.
#include <functional>
#include <span>
#include <string>
#include <string_view>

namespace granmod::theory {

/// Exponential density w(P) = exp(-P/Pbar)/Pbar (paper eq. 1): s = Gamma(4/3) = 0.89298...
double stiffness_factor_exponential();

/// Every contact carries Pbar: s = 1 (the classic Hertz-Mindlin effective medium).
double stiffness_factor_uniform();

/// Gamma density of shape k (> 0) and mean Pbar: s = Gamma(k + 1/3) / (Gamma(k) k^(1/3)).
/// k = 1 is the exponential; s -> 1 as k -> infinity.
/// Accurate to about 1e-15 relative for every finite k > 0 (the series below from k = 30).
double stiffness_factor_gamma(double shape);

/// From this shape on, stiffness_factor_gamma sums the asymptotic series below.
inline constexpr double smallest_asymptotic_gamma_shape = 30.0;

/// ln s(k) by its asymptotic series in 1/k, ten terms (-1/(9k) - 1/(162 k^2) + ...); meant for
/// k >= smallest_asymptotic_gamma_shape.
double log_stiffness_factor_gamma_series(double shape);

struct QuadratureOptions {
  double relative_tolerance = 1e-12;
  std::size_t workspace_intervals = 1000;
};

/// Any non-negative density w(P) on [0, inf), not necessarily normalised and of any force scale:
/// s = [I(1/3) / I(0)] / [I(1) / I(0)]^(1/3), I(a) = integral of P^a w(P) dP, by GSL adaptive
/// quadrature (QAGIU). Throws granmod::InvalidArgument if the integrals fail or are not
/// positive and finite.
double stiffness_factor_density(const std::function<double(double)>& density, const QuadratureOptions& options = {});

/// Empirical s = mean(P^(1/3)) / mean(P)^(1/3) of a sample of normal forces (N or normalised):
/// every value finite and >= 0, at least one > 0. Compensated sums keep 1e7 samples accurate.
double stiffness_factor_sample(std::span<const double> forces);

/// A force-distribution law as the theory consumes it: a name for provenance and its factor.
struct ForceAverage {
  std::string name;
  double stiffness_factor;

  static ForceAverage exponential();
  static ForceAverage uniform();
  static ForceAverage gamma(double shape);
  static ForceAverage from_density(std::string name, const std::function<double(double)>& density);
  static ForceAverage from_sample(std::span<const double> forces);
  /// A factor computed elsewhere (e.g. by a fit in stats/); must lie in (0, 1].
  static ForceAverage from_factor(std::string name, double stiffness_factor);
};

/// The force law as the command line's --forces and Python's forces= spell it: "exponential",
/// "uniform", "gamma:K" (K > 0) or "factor:S" (0 < S <= 1). Throws granmod::InvalidArgument
/// without a name in front ("must be exponential, ..."), for the caller to name the option.
ForceAverage parse_force_average(std::string_view text);

}  // namespace granmod::theory
