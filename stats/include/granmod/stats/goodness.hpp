#pragma once
// Goodness of fit and model choice: Kolmogorov-Smirnov, AIC and BIC, seeded bootstrap
// confidence intervals, and the whole model table for a sample.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "granmod/stats/force_laws.hpp"

namespace granmod::stats {

struct KsResult {
  double statistic;  // D = sup |F_n - F|
  /// Asymptotic Kolmogorov p-value with Stephens' (1970) finite-n correction. Exact enough for
  /// n >= 35 when F is fixed in advance; with parameters fitted to the same sample it is
  /// conservative (too large; Lilliefors 1967).
  double p_value;
};

/// Kolmogorov's limiting survival function Q(lambda) = 2 sum_k (-1)^(k-1) exp(-2 k^2 lambda^2).
double kolmogorov_survival(double lambda);

/// D and p for `sorted` (ascending) against the continuous distribution function `cdf`.
KsResult ks_test(std::span<const double> sorted, const std::function<double(double)>& cdf);

struct ParameterInterval {
  std::string name;
  double low;
  double high;
};

struct BootstrapOptions {
  std::size_t replicas = 0;  // 0: no intervals
  std::uint64_t seed = 1;
  double level = 0.95;  // central percentile interval
  /// Called after each replica with (done, total), for progress on long runs.
  std::function<void(std::size_t, std::size_t)> progress;
};

struct ModelFit {
  ForceLaw law;
  double log_likelihood;
  double aic;  // 2 k - 2 ln L
  double bic;  // k ln n - 2 ln L
  KsResult ks;
  std::vector<ParameterInterval> intervals;  // empty without bootstrap
  std::size_t bootstrap_replicas_used = 0;   // replicas whose resample could be fitted
  /// Empty when the fit is within its family's trusted range (see fit_range_problem); else why
  /// not. Such a fit is reported, never chosen as best.
  std::string outside_range;
};

/// Fits each family (in the order given) by maximum likelihood, with KS, AIC, BIC and, when
/// asked, percentile bootstrap intervals: each replica resamples the positive forces with
/// replacement (std::mt19937_64 seeded with options.seed), normalises them again and refits.
/// A resample with no spread (possible for tiny samples) cannot be fitted and is skipped; the
/// intervals come from the replicas used, and none are given when fewer than two were.
std::vector<ModelFit> fit_models(const ForceSample& sample, std::span<const Family> families,
                                 const BootstrapOptions& bootstrap = {});

/// Why a fitted law cannot be trusted, or empty: a log-likelihood that is not finite, a
/// stiffness factor outside (0, 1], or parameters past the family's range, where the spread is
/// not resolved or the solver stopped at its bracket: relative spreads below 1e-6 (gamma shape
/// above 1e12, Weibull shape above 1e6, lognormal sigma below 1e-6), gamma shape below 1e-3,
/// Weibull shape below 0.05, lognormal sigma above 10, Mueth b at -10 or beta at 1e-6 or 1e4.
std::string fit_range_problem(const ForceLaw& law, double log_likelihood);

/// Below this relative spread (standard deviation over mean) of a sample, fit_models marks
/// every fit outside its range.
inline constexpr double smallest_resolved_spread = 1e-6;

/// Index of the lowest AIC among the fits within range; none when every fit is outside it.
std::optional<std::size_t> best_by_aic(std::span<const ModelFit> fits);

/// Exponential tail f > f_min: the rate of exp(-beta (f - f_min)) by maximum likelihood,
/// beta = 1 / mean(f - f_min), with the asymptotic standard error beta / sqrt(n).
struct TailFit {
  double beta;
  double standard_error;
  double f_min;
  std::size_t count;
};
/// Throws granmod::InvalidArgument when fewer than two forces lie above f_min.
TailFit fit_exponential_tail(const ForceSample& sample, double f_min = 1.0);

}  // namespace granmod::stats
