#pragma once
// Families for the normalised normal force f = P / Pbar (Boost.Math shape: a small validated
// value type per family, operations as free functions). All densities live on f > 0.
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "granmod/stats/force_sample.hpp"

namespace granmod::stats {

/// w(f) = rate exp(-rate f).
struct ExponentialLaw {
  double rate;
  explicit ExponentialLaw(double rate);
};

/// w(f) = f^(k-1) exp(-f/theta) / (Gamma(k) theta^k).
struct GammaLaw {
  double shape;
  double scale;
  GammaLaw(double shape, double scale);
};

/// w(f) = (k/lambda) (f/lambda)^(k-1) exp(-(f/lambda)^k).
struct WeibullLaw {
  double shape;
  double scale;
  WeibullLaw(double shape, double scale);
};

/// ln f ~ Normal(log_mean, log_sd^2).
struct LognormalLaw {
  double log_mean;
  double log_sd;
  LognormalLaw(double log_mean, double log_sd);
};

/// Mueth, Jaeger & Nagel (1998): w(f) = a (1 - b exp(-f^2)) exp(-beta f), b <= 1, beta > 0.
/// `a` is not free: it normalises the density, a = 1 / [1/beta - b (sqrt(pi)/2) erfcx(beta/2)].
struct MuethLaw {
  double b;
  double beta;
  double a;                      // derived
  double scaled_erfc_half_beta;  // derived: erfcx(beta/2), used by the CDF
  MuethLaw(double b, double beta);
};

using ForceLaw = std::variant<ExponentialLaw, GammaLaw, WeibullLaw, LognormalLaw, MuethLaw>;

enum class Family { exponential, gamma, weibull, lognormal, mueth };

inline constexpr Family all_families[] = {Family::exponential, Family::gamma, Family::weibull, Family::lognormal,
                                          Family::mueth};

std::string_view to_string(Family family);
/// "exponential", "gamma", "weibull", "lognormal" or "mueth"; throws granmod::InvalidArgument.
Family parse_family(std::string_view name);
Family family_of(const ForceLaw& law);

struct NamedValue {
  std::string name;
  double value;
};

double pdf(const ForceLaw& law, double f);
double cdf(const ForceLaw& law, double f);
double mean(const ForceLaw& law);
/// Every parameter by name (Mueth's derived `a` included, last).
std::vector<NamedValue> parameters(const ForceLaw& law);
/// Free parameters, for AIC and BIC (Mueth: 2, since a is fixed by normalisation).
int free_parameter_count(const ForceLaw& law);
/// Sum of ln w(f_i) over the sample, from its sufficient statistics where the family has them.
double log_likelihood(const ForceLaw& law, const ForceSample& sample);
/// <f^(1/3)> / <f>^(1/3) of the law: closed forms, Mueth by quadrature (theory/, SPEC 3).
double stiffness_factor(const ForceLaw& law);

/// Maximum-likelihood fits. Closed form for exponential and lognormal; Newton iterations
/// (Boost.Math) for the gamma and Weibull shapes; Brent (Boost.Math) over b of the profile
/// likelihood for Mueth, with beta at each b from the mean condition. A degenerate sample (all
/// forces equal, or fewer than two) throws granmod::InvalidArgument.
ForceLaw fit(Family family, const ForceSample& sample);

}  // namespace granmod::stats
