// The refit of the closed form (stats/theory_fit.hpp) on synthetic packings made with known
// coefficients: recovered exactly without noise, within their bootstrap intervals with seeded
// noise; a constrained fit meets the average-strain moduli at Z = 22/3 exactly; the held-out
// error of cross-validation is the noise's; bad calibration sets are refused.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/stats/theory_fit.hpp"
#include "granmod/theory/refit.hpp"

using namespace granmod::stats;
using namespace granmod::theory;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double ratio = 0.8888888888888888;  // K_T/K_N of Hertz-Mindlin at nu = 0.2

// A known truth: the paper's coefficients perturbed, so that the fit cannot find them by
// starting from the paper's.
RefitTheory truth(RefitForm form) {
  RefitTheory t;
  t.form = form;
  t.stiffness_ratio = ratio;
  if (form == RefitForm::paper) {
    t.bulk = {2.5, 10.0, -30.0, 30.0, -10.0};
    t.shear = {4.0, 20.0, -60.0, 70.0, -25.0};
  } else {
    t.bulk = {1.1, -0.05};
    t.shear = {0.3, 0.2};
  }
  t.range = {4.0, 22.0 / 3.0, 1e4, 1e7, 0.0, 1.0};
  return t;
}

// Packings at Z* spread over [4.3, 7.1], three seeds, three pressures; each modulus times
// (1 + noise N(0, 1)) drawn from `seed`.
std::vector<CalibrationPoint> synthetic(const RefitTheory& t, double noise, std::uint64_t seed, int per_group = 4) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<CalibrationPoint> points;
  const double pressures[] = {5e4, 1e6, 1e7};
  int k = 0;
  const int total = 3 * 3 * per_group;
  for (std::uint64_t s = 1; s <= 3; ++s) {
    for (double p : pressures) {
      for (int j = 0; j < per_group; ++j, ++k) {
        const double z = 4.3 + 2.8 * (k + 0.5) / total;
        const auto exact = refit_normalised(t, z);
        points.push_back({z, exact.bulk * (1 + noise * gauss(random)), exact.shear * (1 + noise * gauss(random)), ratio,
                          p, 0.1 * static_cast<double>(s), s});
      }
    }
  }
  return points;
}

}  // namespace

TEST_CASE("without noise the fit recovers the coefficients that made the points", "[stats][refit]") {
  const RefitForm form = GENERATE(RefitForm::paper, RefitForm::scaling);
  const RefitTheory t = truth(form);
  const RefitTheory fit = fit_coefficients(synthetic(t, 0.0, 1), form, false);
  REQUIRE(fit.bulk.size() == refit_coefficient_count(form));
  for (std::size_t k = 0; k < fit.bulk.size(); ++k) {
    CHECK_THAT(fit.bulk[k], WithinAbs(t.bulk[k], 1e-6 * std::max(1.0, std::abs(t.bulk[k]))));
    CHECK_THAT(fit.shear[k], WithinAbs(t.shear[k], 1e-6 * std::max(1.0, std::abs(t.shear[k]))));
  }
  CHECK_THAT(fit.range.z_min, WithinRel(4.3 + 2.8 * 0.5 / 36, 1e-12));
  CHECK(fit.range.pressure_min == 5e4);
  CHECK(fit.range.pressure_max == 1e7);
  CHECK_THAT(fit.range.friction_max, WithinRel(0.3, 1e-12));
}

TEST_CASE("with 2 % noise the true coefficients lie within the bootstrap's 95 % intervals", "[stats][refit]") {
  // Over 40 noisy data sets each interval holds its true coefficient about 37 times (a
  // percentile bootstrap of 36 packings runs a little narrow: 93-96 % over 200 sets); at least 32
  // is asked, which intervals of the wrong width or place miss.
  const RefitForm form = GENERATE(RefitForm::paper, RefitForm::scaling);
  const RefitTheory t = truth(form);
  TheoryFitOptions options;
  options.form = form;
  options.bootstrap_replicas = 200;
  options.seed = 7;
  const std::size_t count = t.bulk.size();
  std::vector<int> bulk_inside(count), shear_inside(count);
  for (std::uint64_t data = 1; data <= 40; ++data) {
    const TheoryFit fit = fit_theory(synthetic(t, 0.02, data), options);
    REQUIRE(fit.bulk_intervals.replicas == 200);
    for (std::size_t k = 0; k < count; ++k) {
      bulk_inside[k] += fit.bulk_intervals.low[k] <= t.bulk[k] && t.bulk[k] <= fit.bulk_intervals.high[k];
      shear_inside[k] += fit.shear_intervals.low[k] <= t.shear[k] && t.shear[k] <= fit.shear_intervals.high[k];
    }
    // The in-sample error is the noise's: median |N(0, 0.02)| = 0.0135, somewhat less once fitted.
    CHECK(fit.in_sample.bulk.median > 0.005);
    CHECK(fit.in_sample.bulk.median < 0.02);
  }
  for (std::size_t k = 0; k < count; ++k) {
    INFO("coefficient " << k);
    CHECK(bulk_inside[k] >= 32);
    CHECK(shear_inside[k] >= 32);
  }
  // The same seed, the same intervals.
  const auto points = synthetic(t, 0.02, 3);
  const TheoryFit fit = fit_theory(points, options), again = fit_theory(points, options);
  CHECK(again.bulk_intervals.low == fit.bulk_intervals.low);
  CHECK(again.shear_intervals.high == fit.shear_intervals.high);
}

TEST_CASE("a constrained fit meets the average-strain moduli at Z = 22/3 exactly", "[stats][refit]") {
  const RefitForm form = GENERATE(RefitForm::paper, RefitForm::scaling);
  const RefitTheory fit = fit_coefficients(synthetic(truth(form), 0.03, 5), form, true);
  const auto at = refit_normalised(fit, 22.0 / 3.0);
  CHECK_THAT(at.bulk, WithinRel(22.0 / 9.0, 1e-13));
  CHECK_THAT(at.shear, WithinRel(22.0 / 3.0 * (2 + 3 * ratio) / 10, 1e-13));
  // The paper's own coefficients come close to it, not exactly (SPEC 4): 11.745 / 5 against 22/9.
  const auto paper = refit_normalised(paper_coefficients(ratio, truth(form).range), 22.0 / 3.0);
  CHECK(std::abs(paper.bulk / (22.0 / 9.0) - 1) > 0.01);
}

TEST_CASE("cross-validation reports the noise level on packings the fit has not seen", "[stats][refit]") {
  const double noise = 0.04;
  const auto points = synthetic(truth(RefitForm::scaling), noise, 11, 6);
  for (const GroupBy by : {GroupBy::seed, GroupBy::pressure}) {
    INFO(group_name(by));
    const CrossValidation cv = cross_validate(points, RefitForm::scaling, false, by);
    CHECK(cv.folds == 3);
    CHECK(cv.skipped_folds == 0);
    CHECK(cv.held_out.bulk.points == points.size());
    // Median of |N(0, sigma)| is 0.674 sigma; a two-coefficient fit on 36 points adds little.
    CHECK(cv.held_out.bulk.median > 0.5 * 0.674 * noise);
    CHECK(cv.held_out.bulk.median < 1.5 * 0.674 * noise);
    CHECK(cv.held_out.shear.median > 0.5 * 0.674 * noise);
    CHECK(cv.held_out.shear.median < 1.5 * 0.674 * noise);
  }
}

TEST_CASE("the paper's coefficients are the bracket polynomials of SPEC 4", "[stats][refit]") {
  const RefitTheory paper = paper_coefficients(ratio, truth(RefitForm::paper).range);
  // At Z = 4 (test_fluctuation.cpp's values): B = 4.7515625, S_N = 2.9609375, S_T = 3.9265625.
  const auto at4 = refit_normalised(paper, 4.0);
  CHECK_THAT(at4.bulk, WithinRel(4.7515625 / 5, 1e-13));
  CHECK_THAT(at4.shear, WithinRel(((1 - ratio) * 2.9609375 + ratio * 3.9265625) / 5, 1e-13));
}

TEST_CASE("calibration sets that cannot be fitted are refused", "[stats][refit]") {
  auto points = synthetic(truth(RefitForm::paper), 0.0, 1);
  auto bad = points;
  bad[3].shear = -1.0;
  CHECK_THROWS_WITH(fit_coefficients(bad, RefitForm::paper, false), Catch::Contains("point 4"));
  bad = points;
  bad[2].stiffness_ratio = 0.8;
  CHECK_THROWS_WITH(fit_coefficients(bad, RefitForm::paper, false), Catch::Contains("one Poisson ratio"));
  std::vector<CalibrationPoint> few(points.begin(), points.begin() + 4);
  CHECK_THROWS_WITH(fit_coefficients(few, RefitForm::paper, false), Catch::Contains("4 distinct Z* for 5"));
  CHECK_NOTHROW(fit_coefficients(few, RefitForm::paper, true));
  CHECK_THROWS_AS(fit_coefficients({}, RefitForm::scaling, false), granmod::InvalidArgument);
}

TEST_CASE("the band holds the fitted curve and narrows with less noise", "[stats][refit]") {
  TheoryFitOptions options;
  options.form = RefitForm::scaling;
  options.bootstrap_replicas = 200;
  const RefitTheory t = truth(RefitForm::scaling);
  const TheoryFit noisy = fit_theory(synthetic(t, 0.04, 2), options);
  const TheoryFit quiet = fit_theory(synthetic(t, 0.01, 2), options);
  REQUIRE(noisy.band.size() == static_cast<std::size_t>(refit_band_points));
  CHECK(noisy.band.front().z == noisy.theory.range.z_min);
  CHECK_THAT(noisy.band.back().z, WithinRel(noisy.theory.range.z_max, 1e-12));
  double noisy_width = 0.0, quiet_width = 0.0;
  for (std::size_t j = 0; j < noisy.band.size(); ++j) {
    const auto& b = noisy.band[j];
    CHECK(b.low.bulk <= b.fit.bulk);
    CHECK(b.fit.bulk <= b.high.bulk);
    CHECK(b.low.shear <= b.fit.shear);
    CHECK(b.fit.shear <= b.high.shear);
    noisy_width += (b.high.bulk - b.low.bulk) / b.fit.bulk;
    quiet_width += (quiet.band[j].high.bulk - quiet.band[j].low.bulk) / quiet.band[j].fit.bulk;
  }
  // The band's width goes as the noise: a quarter of the noise, about a quarter of the width.
  CHECK(quiet_width / noisy_width > 0.15);
  CHECK(quiet_width / noisy_width < 0.4);
}
