#include "granmod/stats/goodness.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "granmod/base/errors.hpp"
#include "granmod/base/portable_random.hpp"
#include "granmod/theory/compensated_sum.hpp"

namespace granmod::stats {

double kolmogorov_survival(double lambda) {
  if (lambda <= 0.0) return 1.0;
  // Below lambda ~ 0.2 the alternating series needs many terms and Q is 1 to double precision.
  if (lambda < 0.2) return 1.0;
  double sum = 0.0;
  double sign = 1.0;
  for (int k = 1; k <= 100; ++k) {
    const double term = sign * std::exp(-2.0 * k * k * lambda * lambda);
    sum += term;
    if (std::abs(term) < 1e-17 * std::abs(sum)) break;
    sign = -sign;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

KsResult ks_test(std::span<const double> sorted, const std::function<double(double)>& cdf) {
  if (sorted.empty()) throw InvalidArgument("KS test: empty sample");
  const double n = static_cast<double>(sorted.size());
  double statistic = 0.0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double value = cdf(sorted[i]);
    const double above = static_cast<double>(i + 1) / n - value;
    const double below = value - static_cast<double>(i) / n;
    statistic = std::max({statistic, above, below});
  }
  const double root_n = std::sqrt(n);
  return {statistic, kolmogorov_survival((root_n + 0.12 + 0.11 / root_n) * statistic)};
}

std::vector<ModelFit> fit_models(const ForceSample& sample, std::span<const Family> families,
                                 const BootstrapOptions& bootstrap) {
  if (families.empty()) throw InvalidArgument("no model families to fit");
  if (!(bootstrap.level > 0.0 && bootstrap.level < 1.0)) {
    throw InvalidArgument("bootstrap level must be in (0, 1), got " + format_number(bootstrap.level));
  }
  const double n = static_cast<double>(sample.size());
  // Forces equal to six digits resolve no family's shape: each fits a narrow peak, and the
  // one-parameter exponential, far off, would be "best" for lack of a competitor.
  const double mean_f = sample.sum() / n;
  CompensatedSum squares;
  for (double f : sample.sorted()) squares.add((f - mean_f) * (f - mean_f));
  const double relative_spread = std::sqrt(squares.value() / n) / mean_f;
  const std::string unresolved = relative_spread < smallest_resolved_spread
                                     ? "the forces' relative spread " + format_number(relative_spread) + " is below " +
                                           format_number(smallest_resolved_spread) + ": no family's shape is resolved"
                                     : std::string();
  std::vector<ModelFit> fits;
  for (Family family : families) {
    ForceLaw law = fit(family, sample);
    const double log_l = log_likelihood(law, sample);
    const double k = free_parameter_count(law);
    const KsResult ks = ks_test(sample.sorted(), [&law](double f) { return cdf(law, f); });
    fits.push_back({law,
                    log_l,
                    2 * k - 2 * log_l,
                    k * std::log(n) - 2 * log_l,
                    ks,
                    {},
                    0,
                    unresolved.empty() ? fit_range_problem(law, log_l) : unresolved});
  }
  if (bootstrap.replicas == 0) return fits;

  // replicate_parameters[model][parameter][replica]
  std::vector<std::vector<std::vector<double>>> replicate_parameters(fits.size());
  std::mt19937_64 engine(bootstrap.seed);
  const auto forces = sample.sorted();
  std::vector<double> resample(forces.size());
  for (std::size_t replica = 0; replica < bootstrap.replicas; ++replica) {
    for (double& value : resample) value = forces[random::below(engine, forces.size())];
    const ForceSample replicate(resample);
    if (!replicate.degenerate()) {
      for (std::size_t m = 0; m < fits.size(); ++m) {
        const auto values = parameters(fit(family_of(fits[m].law), replicate));
        replicate_parameters[m].resize(values.size());
        for (std::size_t p = 0; p < values.size(); ++p) replicate_parameters[m][p].push_back(values[p].value);
        ++fits[m].bootstrap_replicas_used;
      }
    }
    if (bootstrap.progress) bootstrap.progress(replica + 1, bootstrap.replicas);
  }
  const double tail = (1.0 - bootstrap.level) / 2.0;
  auto quantile = [](std::vector<double>& values, double q) {
    // Linear interpolation between order statistics (Hyndman & Fan type 7).
    std::sort(values.begin(), values.end());
    const double position = q * static_cast<double>(values.size() - 1);
    const auto below = static_cast<std::size_t>(std::floor(position));
    const auto above = std::min(below + 1, values.size() - 1);
    return values[below] + (position - static_cast<double>(below)) * (values[above] - values[below]);
  };
  for (std::size_t m = 0; m < fits.size(); ++m) {
    if (fits[m].bootstrap_replicas_used < 2) continue;
    const auto names = parameters(fits[m].law);
    for (std::size_t p = 0; p < names.size(); ++p) {
      auto& values = replicate_parameters[m][p];
      fits[m].intervals.push_back({names[p].name, quantile(values, tail), quantile(values, 1 - tail)});
    }
  }
  return fits;
}

std::string fit_range_problem(const ForceLaw& law, double log_likelihood) {
  if (!std::isfinite(log_likelihood)) return "log-likelihood " + format_number(log_likelihood) + " is not finite";
  const double factor = stiffness_factor(law);
  if (!(factor > 0.0 && factor <= 1.0)) {
    return "stiffness factor " + format_number(factor) + " is outside (0, 1]";
  }
  auto outside = [](const char* name, double value, double low, double high) -> std::string {
    if (value >= low && value <= high) return {};
    return std::string(name) + " " + format_number(value) + " is outside [" + format_number(low) + ", " +
           format_number(high) + "]";
  };
  switch (family_of(law)) {
    case Family::exponential:
      return {};
    case Family::gamma:
      return outside("shape", std::get<GammaLaw>(law).shape, 1e-3, 1e12);
    case Family::weibull:
      return outside("shape", std::get<WeibullLaw>(law).shape, 0.05, 1e6);
    case Family::lognormal:
      return outside("log_sd", std::get<LognormalLaw>(law).log_sd, 1e-6, 10.0);
    case Family::mueth: {
      const auto& mueth = std::get<MuethLaw>(law);
      // The fit's brackets: b in [-10, 1), beta in [1e-6, 1e4] (force_laws.cpp); a root at an
      // end is the solver's edge, not the sample's optimum.
      if (auto problem = outside("b", mueth.b, -10.0 + 1e-6, 1.0); !problem.empty()) return problem;
      return outside("beta", mueth.beta, 1e-6 * (1 + 1e-6), 1e4 * (1 - 1e-6));
    }
  }
  return {};
}

std::optional<std::size_t> best_by_aic(std::span<const ModelFit> fits) {
  if (fits.empty()) throw InvalidArgument("no fits to choose from");
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < fits.size(); ++i) {
    if (!fits[i].outside_range.empty()) continue;
    if (!best || fits[i].aic < fits[*best].aic) best = i;
  }
  return best;
}

TailFit fit_exponential_tail(const ForceSample& sample, double f_min) {
  require_finite("tail threshold f_min", f_min);
  if (f_min < 0.0) throw InvalidArgument("tail threshold f_min must be >= 0, got " + format_number(f_min));
  const auto forces = sample.sorted();
  const auto first = std::upper_bound(forces.begin(), forces.end(), f_min);
  const auto count = static_cast<std::size_t>(forces.end() - first);
  if (count < 2) {
    throw InvalidArgument("tail fit: " + std::to_string(count) +
                          " normalised force(s) above f_min = " + format_number(f_min) + "; need at least 2");
  }
  CompensatedSum excess;
  for (auto it = first; it != forces.end(); ++it) excess.add(*it - f_min);
  const double beta = static_cast<double>(count) / excess.value();
  return {beta, beta / std::sqrt(static_cast<double>(count)), f_min, count};
}

}  // namespace granmod::stats
