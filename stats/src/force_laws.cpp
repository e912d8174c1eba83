#include "granmod/stats/force_laws.hpp"

#include <gsl/gsl_sf_erf.h>

#include <boost/math/policies/policy.hpp>
#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <boost/math/special_functions/log1p.hpp>
#include <boost/math/special_functions/trigamma.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "granmod/base/errors.hpp"
#include "granmod/theory/compensated_sum.hpp"
#include "granmod/theory/force_average.hpp"

namespace granmod::stats {
namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// Boost.Math promotes double to long double internally by default, which makes gamma_p four
// to six times slower for no accuracy we need (KS on 10^6 forces resolves 1e-6).
using DoublePolicy = boost::math::policies::policy<boost::math::policies::promote_double<false>>;

constexpr double sqrt_pi = 1.772453850905516027298167483341145;

// Scaled complementary error function exp(y^2) erfc(y), y >= 0, without overflow.
double erfcx(double y) { return std::exp(y * y + gsl_sf_log_erfc(y)); }

// Mueth normalisation integral D = int_0^inf (1 - b e^(-f^2)) e^(-beta f) df
//   = 1/beta - b h(beta),  h(beta) = int e^(-f^2 - beta f) = (sqrt(pi)/2) erfcx(beta/2),
// and its first moment M = int f (1 - b e^(-f^2)) e^(-beta f) df = 1/beta^2 - b (1/2 - beta h/2).
struct MuethIntegrals {
  double normalisation;
  double first_moment;
};

MuethIntegrals mueth_integrals(double b, double beta) {
  const double h = sqrt_pi / 2 * erfcx(beta / 2);
  return {1 / beta - b * h, 1 / (beta * beta) - b * (0.5 - beta * h / 2)};
}

// Above this shape Boost's incomplete gamma gives up (its series exceeds its iteration limit
// near x = k from k = 1e11, double policy): a sample of nearly equal forces, such as a small
// crystal's, fits shapes of 1e12 and more. There the Wilson-Hilferty transform stands in
// (Johnson, Kotz and Balakrishnan, Continuous Univariate Distributions 1, ch. 17): (x/k)^(1/3)
// is normal with mean 1 - 1/(9k) and variance 1/(9k); its CDF is within about 0.005 / k of
// Boost's (5e-9 at k = 1e6, 5e-11 at 1e8).
constexpr double largest_series_shape = 1e10;

struct WilsonHilferty {
  double w;      // the standard normal variable
  double dw_dx;  // its derivative in x = f / scale
};
WilsonHilferty wilson_hilferty(double shape, double x) {
  const double sd = 1 / (3 * std::sqrt(shape));
  const double root = std::cbrt(x / shape);
  return {(root - (1 - sd * sd)) / sd, root / (3 * x * sd)};
}

double gamma_pdf(const GammaLaw& l, double f) {
  const double x = f / l.scale;
  if (l.shape <= largest_series_shape) return boost::math::gamma_p_derivative(l.shape, x, DoublePolicy()) / l.scale;
  const auto t = wilson_hilferty(l.shape, x);
  return std::exp(-t.w * t.w / 2) / std::sqrt(2 * std::numbers::pi) * t.dw_dx / l.scale;
}

double gamma_cdf(const GammaLaw& l, double f) {
  const double x = f / l.scale;
  if (l.shape <= largest_series_shape) return boost::math::gamma_p(l.shape, x, DoublePolicy());
  return 0.5 * std::erfc(-wilson_hilferty(l.shape, x).w / std::numbers::sqrt2);
}

double mueth_mean(double b, double beta) {
  const auto integrals = mueth_integrals(b, beta);
  return integrals.first_moment / integrals.normalisation;
}

void require_fittable(const ForceSample& sample) {
  if (sample.size() < 2 || sample.degenerate()) {
    throw InvalidArgument("force sample of " + std::to_string(sample.size()) +
                          " positive value(s) with no spread: a distribution needs at least two "
                          "different forces to be fitted");
  }
}

constexpr int root_digits = 50;  // bits of precision asked of the Boost root finders

// ln k - psi(k) and its derivative 1/k - psi'(k). At large k each is a difference of nearly
// equal numbers (ln k - psi(k) = 5e-17 at k = 1e16, beside 36.8), so from k = 20 on they are
// their asymptotic series (DLMF 5.15.8, 5.11.2): ln k - psi(k) = 1/(2k) + sum B_2n / (2n k^2n),
// the first neglected term below 1e-19 relative there.
constexpr double smallest_series_digamma_shape = 20.0;

std::pair<double, double> log_minus_digamma(double k) {
  if (k < smallest_series_digamma_shape) {
    return {std::log(k) - boost::math::digamma(k, DoublePolicy()), 1 / k - boost::math::trigamma(k, DoublePolicy())};
  }
  // B_2n for n = 1..7.
  static constexpr double bernoulli[] = {1.0 / 6, -1.0 / 30, 1.0 / 42, -1.0 / 30, 5.0 / 66, -691.0 / 2730, 7.0 / 6};
  const double x2 = 1 / (k * k);
  double value = 0.0;
  double slope = 0.0;
  for (int n = 7; n >= 1; --n) {
    value = (value + bernoulli[n - 1] / (2 * n)) * x2;
    slope = (slope - bernoulli[n - 1]) * x2;
  }
  return {1 / (2 * k) + value, -1 / (2 * k * k) + slope / k};
}

// Binet's function mu(k) = ln Gamma(k) - [(k - 1/2) ln k - k + ln(2 pi)/2], by its series from
// k = 20 on (DLMF 5.11.1; next term below 1e-17 relative), where the difference cancels.
double stirling_remainder(double k) {
  if (k < smallest_series_digamma_shape) {
    return std::lgamma(k) - ((k - 0.5) * std::log(k) - k + 0.5 * std::log(2 * std::numbers::pi));
  }
  const double x2 = 1 / (k * k);
  return (1.0 / 12 + x2 * (-1.0 / 360 + x2 * (1.0 / 1260 + x2 * (-1.0 / 1680 + x2 / 1188)))) / k;
}

// x - 1 - ln x >= 0 for x > 0, without cancellation near x = 1: the terms of the gamma
// likelihood and of its sufficient statistic s, written so that nearly equal forces keep their
// precision (forces of 1 +- 1e-8 give s = 5e-17, which ln(mean) - mean(ln) loses entirely).
double excess_over_log(double x, double log_x) {
  const double d = x - 1;
  return std::abs(d) < 0.5 ? -boost::math::log1pmx(d, DoublePolicy()) : d - log_x;
}

// sum over the sample of f/m - 1 - ln(f/m), compensated.
double summed_excess_over_log(const ForceSample& sample, double m) {
  const double log_m = std::log(m);
  CompensatedSum excess;
  const auto forces = sample.sorted();
  const auto logs = sample.log_sorted();
  for (std::size_t i = 0; i < forces.size(); ++i) excess.add(excess_over_log(forces[i] / m, logs[i] - log_m));
  return excess.value();
}

ForceLaw fit_gamma(const ForceSample& sample) {
  const double n = static_cast<double>(sample.size());
  // MLE: ln k - psi(k) = s = ln(mean f) - mean(ln f) > 0 (Jensen), theta = mean / k. With
  // m = mean f, s = mean(f/m - 1 - ln(f/m)): a mean of non-negative terms.
  const double mean_f = sample.sum() / n;
  const double s = summed_excess_over_log(sample, mean_f) / n;
  if (!(s > 0.0)) throw InvalidArgument("gamma fit: sample has no spread (ln mean - mean ln <= 0)");
  // Minka's (2002) starting value is within 1.5 % of the root for every s.
  const double start = (3 - s + std::sqrt((s - 3) * (s - 3) + 24 * s)) / (12 * s);
  auto equation = [s](double k) {
    const auto [value, slope] = log_minus_digamma(k);
    return std::make_pair(value - s, slope);
  };
  std::uintmax_t iterations = 100;
  const double shape =
      boost::math::tools::newton_raphson_iterate(equation, start, start / 100, start * 100, root_digits, iterations);
  return GammaLaw(shape, mean_f / shape);
}

// ln L = n [ln(k / 2 pi)/2 - mu(k)] - sum ln f - k sum (f/m - 1 - ln(f/m)), m = k theta: the
// same as n [k ln k - ln Gamma(k) - k ln m] + (k - 1) sum ln f - k sum f / m, but without the
// cancellation of terms of size n k ln k at large k.
double gamma_log_likelihood(const GammaLaw& l, const ForceSample& sample) {
  const double n = static_cast<double>(sample.size());
  return n * (0.5 * std::log(l.shape / (2 * std::numbers::pi)) - stirling_remainder(l.shape)) - sample.sum_log() -
         l.shape * summed_excess_over_log(sample, l.shape * l.scale);
}

ForceLaw fit_weibull(const ForceSample& sample) {
  const auto logs = sample.log_sorted();
  const double n = static_cast<double>(logs.size());
  const double mean_log = sample.sum_log() / n;
  const double log_max = logs.back();
  // MLE shape solves g(k) = S1/S0 - 1/k - mean(ln f) = 0 with S_j = sum f^k (ln f)^j; g is
  // increasing. Weights are scaled by f_max^k so nothing overflows at large k.
  auto equation = [&](double k) {
    CompensatedSum s0, s1, s2;
    for (double log_f : logs) {
      const double w = std::exp(k * (log_f - log_max));
      s0.add(w);
      s1.add(w * log_f);
      s2.add(w * log_f * log_f);
    }
    const double r1 = s1.value() / s0.value();
    const double r2 = s2.value() / s0.value();
    return std::make_pair(r1 - 1 / k - mean_log, (r2 - r1 * r1) + 1 / (k * k));
  };
  // Start from the moments of ln f: its standard deviation is pi / (k sqrt 6).
  CompensatedSum spread;
  for (double log_f : logs) spread.add((log_f - mean_log) * (log_f - mean_log));
  const double sd_log = std::sqrt(spread.value() / n);
  const double start = std::numbers::pi / (sd_log * std::sqrt(6.0));
  std::uintmax_t iterations = 100;
  const double shape =
      boost::math::tools::newton_raphson_iterate(equation, start, start / 100, start * 100, root_digits, iterations);
  CompensatedSum power_sum;
  for (double log_f : logs) power_sum.add(std::exp(shape * (log_f - log_max)));
  const double scale = std::exp(log_max + std::log(power_sum.value() / n) / shape);
  return WeibullLaw(shape, scale);
}

ForceLaw fit_lognormal(const ForceSample& sample) {
  const auto logs = sample.log_sorted();
  const double n = static_cast<double>(logs.size());
  const double log_mean = sample.sum_log() / n;
  CompensatedSum spread;
  for (double log_f : logs) spread.add((log_f - log_mean) * (log_f - log_mean));
  return LognormalLaw(log_mean, std::sqrt(spread.value() / n));
}

// beta at fixed b: the likelihood's beta-equation says the model mean equals the sample mean.
double mueth_beta_for(double b, double sample_mean) {
  auto residual = [b, sample_mean](double beta) { return mueth_mean(b, beta) - sample_mean; };
  boost::math::tools::eps_tolerance<double> tolerance(root_digits);
  std::uintmax_t iterations = 200;
  const auto bracket = boost::math::tools::toms748_solve(residual, 1e-6, 1e4, tolerance, iterations);
  return (bracket.first + bracket.second) / 2;
}

ForceLaw fit_mueth(const ForceSample& sample) {
  const auto forces = sample.sorted();
  const double n = static_cast<double>(forces.size());
  const double sample_mean = sample.sum() / n;
  // 1 - b e^(-f^2) = (1 - b) + b m with m = -expm1(-f^2): exact as f -> 0 and b -> 1.
  std::vector<double> m(forces.size());
  for (std::size_t i = 0; i < forces.size(); ++i) m[i] = -std::expm1(-forces[i] * forces[i]);
  auto negative_profile = [&](double b) {
    const double beta = mueth_beta_for(b, sample_mean);
    CompensatedSum log_shape;
    for (double mi : m) log_shape.add(std::log1p(-b + b * mi));
    return n * std::log(mueth_integrals(b, beta).normalisation) - log_shape.value() + beta * sample.sum();
  };
  // b in [-10, 1): b <= 1 keeps w(0) >= 0; far below -10 the law is a narrow peak at f = 0.
  std::uintmax_t iterations = 200;
  const auto best = boost::math::tools::brent_find_minima(negative_profile, -10.0, 1.0 - 1e-9, 40, iterations);
  const double b = best.first;
  return MuethLaw(b, mueth_beta_for(b, sample_mean));
}

}  // namespace

ExponentialLaw::ExponentialLaw(double rate_) : rate(rate_) { require_positive("exponential rate", rate); }

GammaLaw::GammaLaw(double shape_, double scale_) : shape(shape_), scale(scale_) {
  require_positive("gamma shape", shape);
  require_positive("gamma scale", scale);
}

WeibullLaw::WeibullLaw(double shape_, double scale_) : shape(shape_), scale(scale_) {
  require_positive("Weibull shape", shape);
  require_positive("Weibull scale", scale);
}

LognormalLaw::LognormalLaw(double log_mean_, double log_sd_) : log_mean(log_mean_), log_sd(log_sd_) {
  require_finite("lognormal log-mean", log_mean);
  require_positive("lognormal log-sd", log_sd);
}

MuethLaw::MuethLaw(double b_, double beta_) : b(b_), beta(beta_), a(0.0), scaled_erfc_half_beta(0.0) {
  require_finite("Mueth b", b);
  if (b > 1.0) throw InvalidArgument("Mueth b must be <= 1 (w(0) >= 0), got " + format_number(b));
  require_positive("Mueth beta", beta);
  a = 1.0 / mueth_integrals(b, beta).normalisation;
  scaled_erfc_half_beta = erfcx(beta / 2);
}

std::string_view to_string(Family family) {
  switch (family) {
    case Family::exponential:
      return "exponential";
    case Family::gamma:
      return "gamma";
    case Family::weibull:
      return "weibull";
    case Family::lognormal:
      return "lognormal";
    case Family::mueth:
      return "mueth";
  }
  return "unknown";
}

Family parse_family(std::string_view name) {
  for (Family family : all_families) {
    if (to_string(family) == name) return family;
  }
  throw InvalidArgument("unknown model '" + std::string(name) +
                        "'; the models are exponential, gamma, weibull, lognormal, mueth");
}

Family family_of(const ForceLaw& law) {
  return std::visit(
      Overloaded{[](const ExponentialLaw&) { return Family::exponential; },
                 [](const GammaLaw&) { return Family::gamma; }, [](const WeibullLaw&) { return Family::weibull; },
                 [](const LognormalLaw&) { return Family::lognormal; }, [](const MuethLaw&) { return Family::mueth; }},
      law);
}

double pdf(const ForceLaw& law, double f) {
  if (f <= 0.0) return 0.0;
  return std::visit(
      Overloaded{[f](const ExponentialLaw& l) { return l.rate * std::exp(-l.rate * f); },
                 [f](const GammaLaw& l) { return gamma_pdf(l, f); },
                 [f](const WeibullLaw& l) {
                   const double x = f / l.scale;
                   return l.shape / l.scale * std::pow(x, l.shape - 1) * std::exp(-std::pow(x, l.shape));
                 },
                 [f](const LognormalLaw& l) {
                   const double z = (std::log(f) - l.log_mean) / l.log_sd;
                   return std::exp(-z * z / 2) / (f * l.log_sd * std::sqrt(2 * std::numbers::pi));
                 },
                 [f](const MuethLaw& l) { return l.a * (1 - l.b * std::exp(-f * f)) * std::exp(-l.beta * f); }},
      law);
}

double cdf(const ForceLaw& law, double f) {
  if (f <= 0.0) return 0.0;
  return std::visit(Overloaded{[f](const ExponentialLaw& l) { return -std::expm1(-l.rate * f); },
                               [f](const GammaLaw& l) { return gamma_cdf(l, f); },
                               [f](const WeibullLaw& l) { return -std::expm1(-std::pow(f / l.scale, l.shape)); },
                               [f](const LognormalLaw& l) {
                                 return 0.5 * std::erfc(-(std::log(f) - l.log_mean) / (l.log_sd * std::numbers::sqrt2));
                               },
                               [f](const MuethLaw& l) {
                                 // int_0^f e^(-t^2 - beta t) dt = (sqrt(pi)/2) [erfcx(beta/2) - erfcx(f + beta/2)
                                 // e^(-f^2 - beta f)]
                                 const double gaussian_part =
                                     sqrt_pi / 2 *
                                     (l.scaled_erfc_half_beta - erfcx(f + l.beta / 2) * std::exp(-f * f - l.beta * f));
                                 const double value = l.a * (-std::expm1(-l.beta * f) / l.beta - l.b * gaussian_part);
                                 return std::min(1.0, std::max(0.0, value));
                               }},
                    law);
}

double mean(const ForceLaw& law) {
  return std::visit(Overloaded{[](const ExponentialLaw& l) { return 1 / l.rate; },
                               [](const GammaLaw& l) { return l.shape * l.scale; },
                               [](const WeibullLaw& l) { return l.scale * std::tgamma(1 + 1 / l.shape); },
                               [](const LognormalLaw& l) { return std::exp(l.log_mean + l.log_sd * l.log_sd / 2); },
                               [](const MuethLaw& l) { return mueth_mean(l.b, l.beta); }},
                    law);
}

std::vector<NamedValue> parameters(const ForceLaw& law) {
  return std::visit(Overloaded{[](const ExponentialLaw& l) {
                                 return std::vector<NamedValue>{{"rate", l.rate}};
                               },
                               [](const GammaLaw& l) {
                                 return std::vector<NamedValue>{{"shape", l.shape}, {"scale", l.scale}};
                               },
                               [](const WeibullLaw& l) {
                                 return std::vector<NamedValue>{{"shape", l.shape}, {"scale", l.scale}};
                               },
                               [](const LognormalLaw& l) {
                                 return std::vector<NamedValue>{{"log_mean", l.log_mean}, {"log_sd", l.log_sd}};
                               },
                               [](const MuethLaw& l) {
                                 return std::vector<NamedValue>{{"b", l.b}, {"beta", l.beta}, {"a", l.a}};
                               }},
                    law);
}

int free_parameter_count(const ForceLaw& law) { return std::holds_alternative<ExponentialLaw>(law) ? 1 : 2; }

double log_likelihood(const ForceLaw& law, const ForceSample& sample) {
  const double n = static_cast<double>(sample.size());
  return std::visit(Overloaded{[&](const ExponentialLaw& l) { return n * std::log(l.rate) - l.rate * sample.sum(); },
                               [&](const GammaLaw& l) { return gamma_log_likelihood(l, sample); },
                               [&](const WeibullLaw& l) {
                                 const double log_scale = std::log(l.scale);
                                 CompensatedSum power_sum;
                                 for (double log_f : sample.log_sorted())
                                   power_sum.add(std::exp(l.shape * (log_f - log_scale)));
                                 return n * (std::log(l.shape) - l.shape * log_scale) +
                                        (l.shape - 1) * sample.sum_log() - power_sum.value();
                               },
                               [&](const LognormalLaw& l) {
                                 CompensatedSum squares;
                                 for (double log_f : sample.log_sorted()) {
                                   squares.add((log_f - l.log_mean) * (log_f - l.log_mean));
                                 }
                                 return -n * std::log(l.log_sd * std::sqrt(2 * std::numbers::pi)) - sample.sum_log() -
                                        squares.value() / (2 * l.log_sd * l.log_sd);
                               },
                               [&](const MuethLaw& l) {
                                 CompensatedSum log_shape;
                                 for (double f : sample.sorted())
                                   log_shape.add(std::log1p(-l.b - l.b * std::expm1(-f * f)));
                                 return n * std::log(l.a) + log_shape.value() - l.beta * sample.sum();
                               }},
                    law);
}

double stiffness_factor(const ForceLaw& law) {
  return std::visit(Overloaded{[](const ExponentialLaw&) { return theory::stiffness_factor_exponential(); },
                               [](const GammaLaw& l) { return theory::stiffness_factor_gamma(l.shape); },
                               [](const WeibullLaw& l) {
                                 // <f^a> = lambda^a Gamma(1 + a/k): s = Gamma(1 + 1/(3k)) / Gamma(1 + 1/k)^(1/3),
                                 // by ln Gamma(1 + x) = log1p(Gamma(1 + x) - 1) so that a narrow law's s,
                                 // within 1e-16 of 1, cannot round above it.
                                 auto log_gamma_1p = [](double x) {
                                   return std::log1p(boost::math::tgamma1pm1(x, DoublePolicy()));
                                 };
                                 return std::exp(log_gamma_1p(1 / (3 * l.shape)) - log_gamma_1p(1 / l.shape) / 3);
                               },
                               // <f^a> = exp(a mu + a^2 sigma^2 / 2): s = exp(-sigma^2 / 9).
                               [](const LognormalLaw& l) { return std::exp(-l.log_sd * l.log_sd / 9); },
                               [&law](const MuethLaw&) {
                                 return theory::stiffness_factor_density([&law](double f) { return pdf(law, f); });
                               }},
                    law);
}

ForceLaw fit(Family family, const ForceSample& sample) {
  require_fittable(sample);
  switch (family) {
    case Family::exponential:
      return ExponentialLaw(static_cast<double>(sample.size()) / sample.sum());
    case Family::gamma:
      return fit_gamma(sample);
    case Family::weibull:
      return fit_weibull(sample);
    case Family::lognormal:
      return fit_lognormal(sample);
    case Family::mueth:
      return fit_mueth(sample);
  }
  throw InvalidArgument("unknown model family");
}

}  // namespace granmod::stats
