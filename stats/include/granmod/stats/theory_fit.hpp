#pragma once
// Fitting the refit closed form (theory/refit.hpp) to measured moduli (issue 25): weighted
// least squares on relative errors, optionally held to the average-strain value at Z = 22/3,
// 95 % intervals from a seeded bootstrap over packings, and leave-one-group-out
// cross-validation (by seed, by pressure) for the error on packings the fit has not seen.
#include <cstdint>
#include <vector>

#include "granmod/theory/refit.hpp"

namespace granmod::stats {

/// One packing's measured moduli as the theory sees them.
struct CalibrationPoint {
  double z_star;           // Z* (rattlers excluded)
  double bulk;             // Theta over phi (1 - x0) <K_N> / (pi d), > 0
  double shear;            // G over the same, > 0
  double stiffness_ratio;  // K_T/K_N
  double pressure;         // p0, Pa (the target: points of one p0 form a group)
  double friction;         // mu_prep
  std::uint64_t seed;
};

struct TheoryFitOptions {
  theory::RefitForm form = theory::RefitForm::paper;
  /// Hold each modulus to its average-strain value at Z = 22/3 (SPEC 4: where the theory meets
  /// it), exactly: one coefficient fewer to fit.
  bool constrained = false;
  int bootstrap_replicas = 1000;  // 0: no intervals
  std::uint64_t seed = 1;         // of the bootstrap
};

/// Z at which a constrained fit meets the average-strain moduli.
inline constexpr double refit_constraint_z = 22.0 / 3.0;

/// Coefficients only. Throws granmod::InvalidArgument for no points, a modulus that is not
/// positive and finite, points of different K_T/K_N (the shear brackets would then separate;
/// not supported), or fewer distinct Z* than coefficients to fit.
theory::RefitTheory fit_coefficients(const std::vector<CalibrationPoint>& points, theory::RefitForm form,
                                     bool constrained);

/// (fit - measured) / measured for each point, bulk and shear.
std::vector<theory::Moduli<double>> relative_residuals(const theory::RefitTheory& theory,
                                                       const std::vector<CalibrationPoint>& points);

struct ErrorSummary {
  double median = 0.0;  // of |relative error|
  double worst = 0.0;
  std::size_t points = 0;
};
struct ModuliErrors {
  ErrorSummary bulk, shear;
};
ModuliErrors summarise(const std::vector<theory::Moduli<double>>& relative_errors);

struct CoefficientIntervals {
  std::vector<double> low, high;  // 2.5 and 97.5 percentiles over the replicas
  int replicas = 0;               // replicas that could be fitted (enough distinct Z*)
};

/// The fitted curve's 95 % band at one Z* (percentiles of the replicas' curves there, so the
/// coefficients' correlations are kept, which their separate intervals lose).
struct BandPoint {
  double z;
  theory::Moduli<double> fit, low, high;
};

/// Points of the band: from the lowest to the highest Z* of the data.
inline constexpr int refit_band_points = 41;

struct TheoryFit {
  theory::RefitTheory theory;
  CoefficientIntervals bulk_intervals, shear_intervals;
  std::vector<BandPoint> band;                    // empty without replicas
  std::vector<theory::Moduli<double>> residuals;  // relative, per point
  ModuliErrors in_sample;
};

/// The fit, its bootstrap intervals (packings drawn with replacement, seeded: the same
/// intervals for the same seed) and its in-sample errors. Range: the points' Z*, p0, mu_prep.
TheoryFit fit_theory(const std::vector<CalibrationPoint>& points, const TheoryFitOptions& options);

enum class GroupBy { seed, pressure };
const char* group_name(GroupBy by);

struct CrossValidation {
  ModuliErrors held_out;          // over the points of every fold, each predicted by a fit without its group
  std::size_t folds = 0;          // groups held out
  std::size_t skipped_folds = 0;  // groups whose rest had too few distinct Z* to fit
};

/// Leave-one-group-out: each group of points (one seed, or one p0) predicted by the fit to
/// all the others.
CrossValidation cross_validate(const std::vector<CalibrationPoint>& points, theory::RefitForm form, bool constrained,
                               GroupBy by);

}  // namespace granmod::stats
