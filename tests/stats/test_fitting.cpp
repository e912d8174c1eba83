// Maximum-likelihood fits, goodness of fit and model choice on seeded synthetic samples.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/stats/goodness.hpp"
#include "samplers.hpp"

using namespace granmod::stats;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using granmod::test::draw;
using granmod::test::draw_mueth;

namespace {

double parameter(const ForceLaw& law, const std::string& name) {
  for (const auto& p : parameters(law)) {
    if (p.name == name) return p.value;
  }
  FAIL("no parameter " << name);
  return 0.0;
}

// beta with mean 1 for the Mueth law at a given b, by bisection on its mean (the normalised
// forces have mean 1, so this is the true beta their fit should recover).
double mueth_beta_with_unit_mean(double b) {
  double lo = 0.1, hi = 20.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = (lo + hi) / 2;
    (mean(MuethLaw(b, mid)) > 1.0 ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

// The truth for each family in normalised units (mean 1), and a sample of it in newtons.
struct Truth {
  Family family;
  std::vector<std::pair<std::string, double>> params;
  std::vector<double> (*sampler)(std::size_t, std::uint64_t);
};

const double mueth_b = 0.75;

std::vector<Truth> truths() {
  // Raw samples carry an arbitrary force scale (mN); normalisation must remove it.
  return {
      {Family::gamma,
       {{"shape", 2.5}, {"scale", 1 / 2.5}},
       [](std::size_t n, std::uint64_t s) { return draw(std::gamma_distribution<double>(2.5, 3e-3), n, s); }},
      {Family::weibull,
       {{"shape", 1.7}, {"scale", 1 / std::tgamma(1 + 1 / 1.7)}},
       [](std::size_t n, std::uint64_t s) { return draw(std::weibull_distribution<double>(1.7, 2e-3), n, s); }},
      {Family::lognormal,
       {{"log_mean", -0.6 * 0.6 / 2}, {"log_sd", 0.6}},
       [](std::size_t n, std::uint64_t s) { return draw(std::lognormal_distribution<double>(-5.0, 0.6), n, s); }},
      {Family::mueth,
       {{"b", mueth_b}, {"beta", mueth_beta_with_unit_mean(mueth_b)}},
       [](std::size_t n, std::uint64_t s) { return draw_mueth(mueth_b, mueth_beta_with_unit_mean(mueth_b), n, s); }},
  };
}

}  // namespace

TEST_CASE("fits recover the true parameters on large samples", "[stats][fit]") {
  for (const Truth& truth : truths()) {
    const ForceSample sample(truth.sampler(200000, 7));
    const ForceLaw law = fit(truth.family, sample);
    for (const auto& [name, value] : truth.params) {
      INFO(to_string(truth.family) << " " << name);
      CHECK_THAT(parameter(law, name), WithinRel(value, 0.02));
    }
  }
  const ForceSample exponential(draw(std::exponential_distribution<double>(250.0), 1000, 3));
  CHECK_THAT(parameter(fit(Family::exponential, exponential), "rate"), WithinRel(1.0, 1e-12));
}

TEST_CASE("fitted parameters maximise the likelihood", "[stats][fit]") {
  for (const Truth& truth : truths()) {
    const ForceSample sample(truth.sampler(3000, 11));
    const ForceLaw law = fit(truth.family, sample);
    const double best = log_likelihood(law, sample);
    const auto values = parameters(law);
    // Perturb each free parameter by +-0.5 %: the log-likelihood must not rise.
    for (int which = 0; which < 2; ++which) {
      for (double step : {-0.005, 0.005}) {
        double p0 = values[0].value, p1 = values[1].value;
        (which == 0 ? p0 : p1) *= 1 + step;
        ForceLaw moved = law;
        switch (truth.family) {
          case Family::gamma:
            moved = GammaLaw(p0, p1);
            break;
          case Family::weibull:
            moved = WeibullLaw(p0, p1);
            break;
          case Family::lognormal:
            moved = LognormalLaw(p0, p1);
            break;
          case Family::mueth:
            moved = MuethLaw(p0, p1);
            break;
          case Family::exponential:
            break;
        }
        INFO(to_string(truth.family) << " parameter " << which << " step " << step);
        CHECK(log_likelihood(moved, sample) <= best + 1e-9 * std::abs(best));
      }
    }
  }
}

TEST_CASE("bootstrap intervals cover the truth at about their level", "[stats][fit][bootstrap]") {
  // 60 replicas of n = 800, 100 bootstrap resamples each, 95 % intervals: the coverage count is
  // Binomial(60, 0.95), mean 57, sd 1.7; percentile intervals under-cover slightly at this n.
  // Accept 50 or more (4 sd below the mean).
  for (const Truth& truth : truths()) {
    const std::size_t replicas = truth.family == Family::mueth ? 30 : 60;
    const std::size_t required = truth.family == Family::mueth ? 24 : 50;
    std::vector<std::size_t> covered(truth.params.size(), 0);
    for (std::size_t r = 0; r < replicas; ++r) {
      const ForceSample sample(truth.sampler(800, 1000 + r));
      BootstrapOptions options;
      options.replicas = 100;
      options.seed = 77 + r;
      const Family family[] = {truth.family};
      const auto fits = fit_models(sample, family, options);
      for (std::size_t p = 0; p < truth.params.size(); ++p) {
        for (const auto& interval : fits[0].intervals) {
          if (interval.name == truth.params[p].first && interval.low <= truth.params[p].second &&
              truth.params[p].second <= interval.high) {
            ++covered[p];
          }
        }
      }
    }
    for (std::size_t p = 0; p < truth.params.size(); ++p) {
      INFO(to_string(truth.family) << " " << truth.params[p].first << ": " << covered[p] << " of " << replicas);
      CHECK(covered[p] >= required);
    }
  }
}

TEST_CASE("the lowest AIC picks the true family when families are well separated", "[stats][fit][aic]") {
  for (const Truth& truth : truths()) {
    for (std::uint64_t seed : {21, 22, 23}) {
      const ForceSample sample(truth.sampler(20000, seed));
      const auto fits = fit_models(sample, all_families);
      INFO(to_string(truth.family) << " seed " << seed);
      CHECK(family_of(fits[best_by_aic(fits).value()].law) == truth.family);
      for (const auto& f : fits) {
        CHECK_THAT(f.aic, WithinRel(2 * free_parameter_count(f.law) - 2 * f.log_likelihood, 1e-15));
        CHECK_THAT(f.bic, WithinRel(free_parameter_count(f.law) * std::log(20000.0) - 2 * f.log_likelihood, 1e-15));
      }
    }
  }
}

TEST_CASE("Kolmogorov survival function: known values", "[stats][ks]") {
  // Q(lambda) critical values of the Kolmogorov distribution: Q(1.3581) = 0.05, Q(1.6276) = 0.01,
  // Q(1.22385) = 0.10 (Smirnov 1948 tables).
  CHECK_THAT(kolmogorov_survival(1.3581), WithinAbs(0.05, 2e-5));
  CHECK_THAT(kolmogorov_survival(1.6276), WithinAbs(0.01, 2e-5));
  CHECK_THAT(kolmogorov_survival(1.22385), WithinAbs(0.10, 2e-5));
  CHECK(kolmogorov_survival(0.0) == 1.0);
  CHECK(kolmogorov_survival(10.0) < 1e-80);
}

TEST_CASE("KS p-values are uniform under the null hypothesis", "[stats][ks]") {
  // 400 samples of 200 gamma forces tested against the true law: the p-values themselves must
  // pass a KS test for uniformity at the 1 % level.
  const GammaLaw truth(2.0, 0.5);
  std::mt19937_64 engine(99);
  std::gamma_distribution<double> gamma(2.0, 0.5);
  std::vector<double> p_values;
  for (int r = 0; r < 400; ++r) {
    std::vector<double> sample(200);
    for (auto& value : sample) value = gamma(engine);
    std::sort(sample.begin(), sample.end());
    p_values.push_back(ks_test(sample, [&](double f) { return cdf(truth, f); }).p_value);
  }
  std::sort(p_values.begin(), p_values.end());
  const auto uniformity = ks_test(p_values, [](double p) { return std::clamp(p, 0.0, 1.0); });
  INFO("D = " << uniformity.statistic);
  CHECK(uniformity.p_value > 0.01);
  // And a wrong law is rejected.
  std::vector<double> sample(2000);
  for (auto& value : sample) value = gamma(engine);
  std::sort(sample.begin(), sample.end());
  CHECK(ks_test(sample, [](double f) { return cdf(ExponentialLaw(1.0), f); }).p_value < 1e-6);
}

TEST_CASE("exponential tail rate with its standard error", "[stats][tail]") {
  // For exponential forces the normalised tail above f_min is again exponential with rate 1.
  const ForceSample sample(draw(std::exponential_distribution<double>(40.0), 100000, 5));
  const TailFit tail = fit_exponential_tail(sample, 1.0);
  CHECK(tail.count > 30000);
  CHECK_THAT(tail.standard_error, WithinRel(tail.beta / std::sqrt(static_cast<double>(tail.count)), 1e-15));
  CHECK(std::abs(tail.beta - 1.0) < 4 * tail.standard_error);
  CHECK_THROWS_AS(fit_exponential_tail(sample, 1e3), granmod::InvalidArgument);
  CHECK_THROWS_AS(fit_exponential_tail(sample, -1.0), granmod::InvalidArgument);
}

TEST_CASE("awkward samples: zeros, bad values, one value, all equal, ten million", "[stats][sample]") {
  const std::vector<double> with_zeros{0.0, 1.0, 2.0, 0.0, 3.0};
  const ForceSample sample(with_zeros);
  CHECK(sample.zero_count() == 2);
  CHECK(sample.size() == 3);
  CHECK_THAT(sample.mean_force(), WithinRel(2.0, 1e-15));
  CHECK_THAT(sample.sum(), WithinRel(3.0, 1e-15));
  CHECK_THROWS_WITH(ForceSample(std::vector<double>{1.0, -2.0}), Catch::Contains("index 1"));
  CHECK_THROWS_AS(ForceSample(std::vector<double>{1.0, std::nan("")}), granmod::InvalidArgument);
  CHECK_THROWS_AS(ForceSample(std::vector<double>{}), granmod::InvalidArgument);
  CHECK_THROWS_AS(ForceSample(std::vector<double>{0.0, 0.0}), granmod::InvalidArgument);
  const ForceSample one(std::vector<double>{2.0});
  const ForceSample equal(std::vector<double>(10, 2.0));
  for (Family family : all_families) {
    CHECK_THROWS_AS(fit(family, one), granmod::InvalidArgument);
    CHECK_THROWS_AS(fit(family, equal), granmod::InvalidArgument);
  }
  // Bootstrap of a tiny sample: resamples with no spread are skipped, not fatal.
  const ForceSample tiny(std::vector<double>{1.0, 2.0, 4.0});
  BootstrapOptions options;
  options.replicas = 50;
  const Family gamma_only[] = {Family::gamma};
  const auto tiny_fits = fit_models(tiny, gamma_only, options);
  CHECK(tiny_fits[0].bootstrap_replicas_used < 50);
  CHECK(tiny_fits[0].bootstrap_replicas_used > 20);  // 3/27 of the resamples repeat one value
  const ForceSample large(draw(std::gamma_distribution<double>(3.0, 1.0), 10'000'000, 8));
  CHECK_THAT(large.sum(), WithinRel(1e7, 1e-13));
  CHECK_THAT(parameter(fit(Family::gamma, large), "shape"), WithinRel(3.0, 5e-3));
}

TEST_CASE("nearly equal forces: the gamma fit keeps its precision, and no family is best", "[stats][fit][edge]") {
  // Forces 1 + c z with z standard normal: a gamma of shape k has relative spread 1/sqrt(k), so
  // the fitted shape is 1 / c^2 up to the sample's own spread (sqrt(2/n) relative, 4.5 % at
  // n = 1000). ln(mean) - mean(ln f) = c^2 / 2 is lost in round-off below c = 1e-8.
  std::mt19937_64 engine(17);
  std::normal_distribution<double> normal;
  std::vector<double> z(1000);
  for (double& value : z) value = normal(engine);
  for (double c : {1e-3, 1e-5, 1e-8}) {
    std::vector<double> forces;
    double squares = 0.0;
    double mean_z = 0.0;
    for (double value : z) mean_z += value / static_cast<double>(z.size());
    for (double value : z) {
      forces.push_back(1.0 + c * value);
      squares += (value - mean_z) * (value - mean_z);
    }
    const double variance = c * c * squares / static_cast<double>(z.size());
    const ForceSample sample(forces);
    const auto law = fit(Family::gamma, sample);
    INFO("c = " << c);
    CHECK_THAT(parameter(law, "shape"), WithinRel(1.0 / variance, 2e-3));
    const double factor = stiffness_factor(law);
    CHECK(factor > 0.0);
    CHECK(factor <= 1.0);
    if (variance > 1e-9) CHECK_THAT(1.0 - factor, WithinRel(variance / 9, 1e-2));  // 1 - s -> 1/(9k)
    // Its likelihood is the normal's with the same mean and variance (the gamma's limit), to
    // 1/sqrt(k): the sample's log-density sum, computed here directly.
    const double normal_log_likelihood =
        -static_cast<double>(z.size()) * (0.5 * std::log(2 * std::numbers::pi * variance) + 0.5);
    CHECK_THAT(log_likelihood(law, sample), WithinRel(normal_log_likelihood, 10 * c + 1e-9));
    const auto fits = fit_models(sample, all_families);
    if (c < smallest_resolved_spread) {
      CHECK_FALSE(best_by_aic(fits).has_value());
      for (const auto& f : fits) CHECK_FALSE(f.outside_range.empty());
    } else {
      REQUIRE(best_by_aic(fits).has_value());
      CHECK(fits[*best_by_aic(fits)].outside_range.empty());
    }
  }
}

TEST_CASE("a fit past its family's range is named, never best", "[stats][fit][edge]") {
  CHECK(fit_range_problem(GammaLaw(2.0, 0.5), -10.0).empty());
  CHECK_THAT(fit_range_problem(GammaLaw(1e13, 1e-13), -10.0), Catch::Matchers::Contains("shape"));
  CHECK_THAT(fit_range_problem(GammaLaw(1e-4, 1e4), -10.0), Catch::Matchers::Contains("shape"));
  CHECK_THAT(fit_range_problem(WeibullLaw(1e7, 1.0), -10.0), Catch::Matchers::Contains("shape"));
  CHECK_THAT(fit_range_problem(LognormalLaw(0.0, 1e-7), -10.0), Catch::Matchers::Contains("log_sd"));
  CHECK_THAT(fit_range_problem(MuethLaw(-10.0, 1.0), -10.0), Catch::Matchers::Contains("b"));
  CHECK_THAT(fit_range_problem(ExponentialLaw(1.0), NAN), Catch::Matchers::Contains("not finite"));
  std::vector<ModelFit> fits{{ExponentialLaw(1.0), -5.0, 12.0, 13.0, {}, {}, 0, ""},
                             {GammaLaw(1e13, 1e-13), 50.0, -96.0, -95.0, {}, {}, 0, "shape"}};
  REQUIRE(best_by_aic(fits).has_value());
  CHECK(*best_by_aic(fits) == 0);  // the lower AIC is outside its range
}
