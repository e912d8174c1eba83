#include "granmod/stats/theory_fit.hpp"

#include <gsl/gsl_multifit.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <set>

#include "granmod/base/errors.hpp"
#include "granmod/base/portable_random.hpp"

namespace granmod::stats {

using theory::Moduli;
using theory::RefitForm;
using theory::RefitModulus;
using theory::RefitTheory;

namespace {

double measured(const CalibrationPoint& point, RefitModulus modulus) {
  return modulus == RefitModulus::bulk ? point.bulk : point.shear;
}

// Least squares by GSL's SVD (the paper's basis Z, Z^-3, Z^-2, Z^-1, 1 is close to collinear
// over a Z* range of 4 to 7: normal equations would square its condition number).
std::vector<double> least_squares(const std::vector<std::vector<double>>& rows, const std::vector<double>& rhs) {
  const std::size_t n = rows.size(), p = rows.front().size();
  std::unique_ptr<gsl_matrix, decltype(&gsl_matrix_free)> x(gsl_matrix_alloc(n, p), gsl_matrix_free);
  std::unique_ptr<gsl_matrix, decltype(&gsl_matrix_free)> cov(gsl_matrix_alloc(p, p), gsl_matrix_free);
  std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> y(gsl_vector_alloc(n), gsl_vector_free);
  std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> c(gsl_vector_alloc(p), gsl_vector_free);
  std::unique_ptr<gsl_multifit_linear_workspace, decltype(&gsl_multifit_linear_free)> work(
      gsl_multifit_linear_alloc(n, p), gsl_multifit_linear_free);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < p; ++k) gsl_matrix_set(x.get(), i, k, rows[i][k]);
    gsl_vector_set(y.get(), i, rhs[i]);
  }
  double chi_squared = 0.0;
  if (gsl_multifit_linear(x.get(), y.get(), c.get(), cov.get(), &chi_squared, work.get()) != GSL_SUCCESS) {
    throw InvalidArgument("refit: the least-squares solve failed");
  }
  std::vector<double> solution(p);
  for (std::size_t k = 0; k < p; ++k) solution[k] = gsl_vector_get(c.get(), k);
  return solution;
}

// Minimises sum ((basis . c) / y - 1)^2, the relative errors; constrained, basis(22/3) . c is
// the average-strain value exactly: the coefficient with the largest weight in that row is
// eliminated and recovered from it.
std::vector<double> fit_modulus(const std::vector<CalibrationPoint>& points, const std::vector<std::size_t>& sample,
                                RefitForm form, RefitModulus modulus, bool constrained, double stiffness_ratio) {
  const std::size_t p = theory::refit_coefficient_count(form);
  std::vector<std::vector<double>> rows;
  std::vector<double> rhs;
  for (const std::size_t i : sample) {
    const auto& point = points[i];
    auto row = theory::refit_basis(form, modulus, point.z_star, stiffness_ratio);
    for (double& v : row) v /= measured(point, modulus);
    rows.push_back(std::move(row));
    rhs.push_back(1.0);
  }
  if (!constrained) return least_squares(rows, rhs);
  const auto at = theory::refit_basis(form, modulus, refit_constraint_z, stiffness_ratio);
  const double target = theory::average_strain_normalised(modulus, refit_constraint_z, stiffness_ratio);
  std::size_t pivot = 0;
  for (std::size_t k = 1; k < p; ++k) {
    if (std::abs(at[k]) > std::abs(at[pivot])) pivot = k;
  }
  // c_pivot = (target - sum_{k != pivot} at_k c_k) / at_pivot.
  std::vector<std::vector<double>> reduced;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::vector<double> row;
    for (std::size_t k = 0; k < p; ++k) {
      if (k != pivot) row.push_back(rows[i][k] - rows[i][pivot] * at[k] / at[pivot]);
    }
    rhs[i] -= rows[i][pivot] * target / at[pivot];
    reduced.push_back(std::move(row));
  }
  const auto remaining = least_squares(reduced, rhs);
  std::vector<double> c(p);
  double rest = 0.0;
  for (std::size_t k = 0, j = 0; k < p; ++k) {
    if (k == pivot) continue;
    c[k] = remaining[j++];
    rest += at[k] * c[k];
  }
  c[pivot] = (target - rest) / at[pivot];
  return c;
}

std::size_t distinct_z(const std::vector<CalibrationPoint>& points, const std::vector<std::size_t>& sample) {
  std::set<double> z;
  for (const std::size_t i : sample) z.insert(points[i].z_star);
  return z.size();
}

std::size_t free_coefficients(RefitForm form, bool constrained) {
  return theory::refit_coefficient_count(form) - (constrained ? 1 : 0);
}

RefitTheory fit_sample(const std::vector<CalibrationPoint>& points, const std::vector<std::size_t>& sample,
                       RefitForm form, bool constrained) {
  RefitTheory theory;
  theory.form = form;
  theory.stiffness_ratio = points.front().stiffness_ratio;
  theory.bulk = fit_modulus(points, sample, form, RefitModulus::bulk, constrained, theory.stiffness_ratio);
  theory.shear = fit_modulus(points, sample, form, RefitModulus::shear, constrained, theory.stiffness_ratio);
  auto& r = theory.range;
  r.z_min = r.pressure_min = r.friction_min = INFINITY;
  r.z_max = r.pressure_max = r.friction_max = -INFINITY;
  for (const std::size_t i : sample) {
    const auto& point = points[i];
    r.z_min = std::min(r.z_min, point.z_star);
    r.z_max = std::max(r.z_max, point.z_star);
    r.pressure_min = std::min(r.pressure_min, point.pressure);
    r.pressure_max = std::max(r.pressure_max, point.pressure);
    r.friction_min = std::min(r.friction_min, point.friction);
    r.friction_max = std::max(r.friction_max, point.friction);
  }
  return theory;
}

void check_points(const std::vector<CalibrationPoint>& points, RefitForm form, bool constrained) {
  if (points.empty()) throw InvalidArgument("refit: no points to fit");
  const double r = points.front().stiffness_ratio;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& point = points[i];
    const std::string which = "refit: point " + std::to_string(i + 1);
    if (!(point.bulk > 0 && std::isfinite(point.bulk) && point.shear > 0 && std::isfinite(point.shear))) {
      throw InvalidArgument(which + ": the moduli must be positive and finite");
    }
    if (!(point.z_star > 0 && std::isfinite(point.z_star))) throw InvalidArgument(which + ": Z* must be > 0");
    if (!(std::abs(point.stiffness_ratio - r) <= 1e-9 * r)) {
      throw InvalidArgument(which + ": K_T/K_N " + format_number(point.stiffness_ratio) + " differs from " +
                            format_number(r) + " of point 1 (one Poisson ratio per fit)");
    }
  }
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  if (distinct_z(points, all) < free_coefficients(form, constrained)) {
    throw InvalidArgument("refit: " + std::to_string(distinct_z(points, all)) + " distinct Z* for " +
                          std::to_string(free_coefficients(form, constrained)) + " coefficients of each modulus");
  }
}

ErrorSummary summary_of(std::vector<double> magnitudes) {
  ErrorSummary s;
  s.points = magnitudes.size();
  if (magnitudes.empty()) return s;
  std::sort(magnitudes.begin(), magnitudes.end());
  const std::size_t n = magnitudes.size();
  s.median = n % 2 ? magnitudes[n / 2] : 0.5 * (magnitudes[n / 2 - 1] + magnitudes[n / 2]);
  s.worst = magnitudes.back();
  return s;
}

// The q-quantile of sorted values, linear between order statistics (R's type 7).
double quantile(const std::vector<double>& sorted, double q) {
  const double at = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(at));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  return sorted[below] + (at - static_cast<double>(below)) * (sorted[above] - sorted[below]);
}

CoefficientIntervals intervals_of(std::vector<std::vector<double>> replicas) {
  CoefficientIntervals intervals;
  intervals.replicas = static_cast<int>(replicas.size());
  if (replicas.empty()) return intervals;
  const std::size_t p = replicas.front().size();
  for (std::size_t k = 0; k < p; ++k) {
    std::vector<double> values;
    for (const auto& c : replicas) values.push_back(c[k]);
    std::sort(values.begin(), values.end());
    intervals.low.push_back(quantile(values, 0.025));
    intervals.high.push_back(quantile(values, 0.975));
  }
  return intervals;
}

}  // namespace

RefitTheory fit_coefficients(const std::vector<CalibrationPoint>& points, RefitForm form, bool constrained) {
  check_points(points, form, constrained);
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  return fit_sample(points, all, form, constrained);
}

std::vector<Moduli<double>> relative_residuals(const RefitTheory& theory, const std::vector<CalibrationPoint>& points) {
  std::vector<Moduli<double>> residuals;
  for (const auto& point : points) {
    const auto fitted = theory::refit_normalised(theory, point.z_star);
    residuals.push_back({(fitted.bulk - point.bulk) / point.bulk, (fitted.shear - point.shear) / point.shear});
  }
  return residuals;
}

ModuliErrors summarise(const std::vector<Moduli<double>>& relative_errors) {
  std::vector<double> bulk, shear;
  for (const auto& e : relative_errors) {
    bulk.push_back(std::abs(e.bulk));
    shear.push_back(std::abs(e.shear));
  }
  return {summary_of(bulk), summary_of(shear)};
}

TheoryFit fit_theory(const std::vector<CalibrationPoint>& points, const TheoryFitOptions& options) {
  if (options.bootstrap_replicas < 0) throw InvalidArgument("refit: bootstrap replicas must be >= 0");
  TheoryFit fit;
  fit.theory = fit_coefficients(points, options.form, options.constrained);
  fit.residuals = relative_residuals(fit.theory, points);
  fit.in_sample = summarise(fit.residuals);
  std::mt19937_64 random(options.seed);
  std::vector<std::vector<double>> bulk, shear;
  const std::size_t needed = free_coefficients(options.form, options.constrained);
  for (int b = 0; b < options.bootstrap_replicas; ++b) {
    std::vector<std::size_t> sample(points.size());
    for (auto& i : sample) i = granmod::random::below(random, points.size());
    if (distinct_z(points, sample) < needed) continue;  // drawn too few packings to fit at all
    const RefitTheory replica = fit_sample(points, sample, options.form, options.constrained);
    bulk.push_back(replica.bulk);
    shear.push_back(replica.shear);
  }
  if (!bulk.empty()) {
    const auto& r = fit.theory.range;
    for (int j = 0; j < refit_band_points; ++j) {
      const double z = r.z_min + (r.z_max - r.z_min) * j / (refit_band_points - 1);
      std::vector<double> b, g;
      RefitTheory replica = fit.theory;
      for (std::size_t k = 0; k < bulk.size(); ++k) {
        replica.bulk = bulk[k];
        replica.shear = shear[k];
        const auto m = theory::refit_normalised(replica, z);
        b.push_back(m.bulk);
        g.push_back(m.shear);
      }
      std::sort(b.begin(), b.end());
      std::sort(g.begin(), g.end());
      fit.band.push_back({z,
                          theory::refit_normalised(fit.theory, z),
                          {quantile(b, 0.025), quantile(g, 0.025)},
                          {quantile(b, 0.975), quantile(g, 0.975)}});
    }
  }
  fit.bulk_intervals = intervals_of(std::move(bulk));
  fit.shear_intervals = intervals_of(std::move(shear));
  return fit;
}

const char* group_name(GroupBy by) { return by == GroupBy::seed ? "seed" : "pressure"; }

CrossValidation cross_validate(const std::vector<CalibrationPoint>& points, RefitForm form, bool constrained,
                               GroupBy by) {
  check_points(points, form, constrained);
  std::map<double, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < points.size(); ++i) {
    groups[by == GroupBy::seed ? static_cast<double>(points[i].seed) : points[i].pressure].push_back(i);
  }
  CrossValidation result;
  std::vector<Moduli<double>> held_out;
  for (const auto& [key, members] : groups) {
    std::vector<std::size_t> rest;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (std::find(members.begin(), members.end(), i) == members.end()) rest.push_back(i);
    }
    if (distinct_z(points, rest) < free_coefficients(form, constrained)) {
      ++result.skipped_folds;
      continue;
    }
    ++result.folds;
    const RefitTheory theory = fit_sample(points, rest, form, constrained);
    std::vector<CalibrationPoint> test;
    for (const std::size_t i : members) test.push_back(points[i]);
    for (const auto& e : relative_residuals(theory, test)) held_out.push_back(e);
  }
  result.held_out = summarise(held_out);
  return result;
}

}  // namespace granmod::stats
