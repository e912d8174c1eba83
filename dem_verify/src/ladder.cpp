#include "granmod/dem/ladder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "granmod/base/errors.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/stats/force_laws.hpp"
#include "granmod/stats/goodness.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {

namespace {

// Sum of the rattlers' r^3 over everyone's; the number share where the radii are all one.
double rattler_volume_share(const std::vector<double>& radius, const std::vector<bool>& is_rattler,
                            double number_share) {
  const auto [low, high] = std::minmax_element(radius.begin(), radius.end());
  if (*low == *high) return number_share;
  double rattlers = 0.0, all = 0.0;
  for (std::size_t i = 0; i < radius.size(); ++i) {
    const double volume = radius[i] * radius[i] * radius[i];
    all += volume;
    if (is_rattler[i]) rattlers += volume;
  }
  return rattlers / all;
}

}  // namespace

PackingTheory packing_theory(const Scene& scene) {
  auto start = Clock::now();
  const Engine<HertzMindlinNoSlip> engine(scene, {});
  PackingTheory result{};
  result.measurement = measure(engine);
  result.measure_seconds = seconds_since(start);
  const Measurement& m = result.measurement;
  if (m.contacts == 0 || !(m.pressure > 0)) throw InvalidArgument("theory of a packing: the packing carries no stress");
  result.pressure = m.pressure;
  result.rattler_volume_fraction =
      rattler_volume_share(engine.particles().radius, m.coordination.is_rattler, m.coordination.rattler_fraction);

  // The backbone's normal forces and sizes: the contacts and particles that Z* counts.
  const auto& radius = engine.particles().radius;
  std::vector<double> forces;
  theory::ContactSizeSums sizes;
  for (const auto& c : contacts(engine)) {
    if (m.coordination.is_rattler[c.first] || m.coordination.is_rattler[c.second]) continue;
    forces.push_back(c.normal_force);
    sizes.add_contact(2 * radius[c.first], 2 * radius[c.second]);
  }
  for (std::size_t i = 0; i < radius.size(); ++i) {
    if (!m.coordination.is_rattler[i]) sizes.add_particle(2 * radius[i]);
  }
  start = Clock::now();
  const stats::ForceSample sample(forces);
  if (sample.size() < 2) throw InvalidArgument("theory of a packing: fewer than two contact forces");
  // A crystal's forces are equal up to round-off: no family fits them, and the fitted rung
  // says so while the others stand.
  try {
    if (sample.degenerate()) throw InvalidArgument("every contact force is the same");
    const auto fits = stats::fit_models(sample, stats::all_families);
    const auto best_index = stats::best_by_aic(fits);
    if (!best_index) throw InvalidArgument("every family's fit is outside its range: " + fits.front().outside_range);
    const auto& best = fits[*best_index];
    result.fitted_family = stats::family_of(best.law);
    result.fitted_stiffness_factor = stats::stiffness_factor(best.law);
  } catch (const InvalidArgument& error) {
    result.fit_failure = std::string("no force law fits these contact forces (") + error.what() + ")";
    result.fitted_stiffness_factor = NAN;
  }
  result.fit_seconds = seconds_since(start);
  result.sample_stiffness_factor = theory::stiffness_factor_sample(forces);

  theory::PredictionRequest request;
  request.material = scene.material.elastic;
  request.packing =
      theory::PackingState::excluding_rattlers(m.coordination.z_star, m.solid_fraction, result.rattler_volume_fraction);
  request.pressure = m.pressure;
  request.extrapolation = theory::Extrapolation::allow;
  request.forces = theory::ForceAverage::exponential();
  // Unequal spheres: the closed form with the packing's own size moments (size_moments.hpp).
  const auto [smallest, largest] = std::minmax_element(radius.begin(), radius.end());
  if (*smallest != *largest) request.sizes = sizes.moments();
  start = Clock::now();
  result.exponential = theory::predict(request);
  result.prediction_seconds = seconds_since(start);
  if (result.fit_failure.empty()) {
    request.forces = theory::ForceAverage::from_factor("fitted " + std::string(stats::to_string(*result.fitted_family)),
                                                       result.fitted_stiffness_factor);
    result.fitted = theory::predict(request);
  } else {
    const theory::Moduli<double> none{NAN, NAN};
    result.fitted = {NAN, NAN, NAN, NAN, NAN, none, none, {none, none, none}, {}};
  }
  request.forces = theory::ForceAverage::from_factor("measured", result.sample_stiffness_factor);
  result.measured = theory::predict(request);
  result.warnings = result.exponential.warnings;
  return result;
}

const char* to_string(LadderModel model) {
  switch (model) {
    case LadderModel::theory_exponential:
      return "theory_exponential";
    case LadderModel::theory_fitted:
      return "theory_fitted";
    case LadderModel::theory_refit:
      return "theory_refit";
    case LadderModel::affine:
      return "affine";
    case LadderModel::local_particle:
      return "local_particle";
    case LadderModel::local_pair:
      return "local_pair";
    case LadderModel::linear_response:
      return "linear_response";
    case LadderModel::nonlinear:
      break;
  }
  return "nonlinear";
}

Ladder run_ladder(const Scene& scene, const LadderOptions& options) {
  Ladder ladder{};
  auto announce = [&](LadderModel model) {
    if (options.on_rung) options.on_rung(model);
  };
  auto add = [&](LadderModel model, double bulk, double shear, double seconds) {
    ladder.rungs.push_back({model, bulk, shear, seconds, 0.0, 0.0, {}});
  };

  announce(LadderModel::theory_exponential);
  ladder.theory = packing_theory(scene);
  const PackingTheory& theory = ladder.theory;
  add(LadderModel::theory_exponential, theory.exponential.fluctuation.bulk, theory.exponential.fluctuation.shear,
      theory.measure_seconds + theory.prediction_seconds);
  announce(LadderModel::theory_fitted);
  add(LadderModel::theory_fitted, theory.fitted.fluctuation.bulk, theory.fitted.fluctuation.shear,
      theory.measure_seconds + theory.fit_seconds + theory.prediction_seconds);
  ladder.rungs.back().failure = theory.fit_failure;
  if (options.refit) {
    announce(LadderModel::theory_refit);
    const auto start = Clock::now();
    const double z = theory.measurement.coordination.z_star;
    const auto normalised = theory::refit_normalised(*options.refit, z);
    const double scale = theory.exponential.modulus_scale;
    const auto& e = theory.exponential;
    for (const auto& w :
         theory::refit_range_warnings(*options.refit, z, theory.pressure, e.tangential_stiffness / e.normal_stiffness))
      ladder.theory.warnings.push_back("theory_refit: " + w);
    add(LadderModel::theory_refit, normalised.bulk * scale, normalised.shear * scale,
        theory.measure_seconds + seconds_since(start));
  }

  // The network rungs and the probe follow the probe's law; the theory's are the paper's no-slip
  // closed form whatever it is.
  const bool rotations = options.probe.law == ProbeLaw::no_slip;
  if (!rotations) {
    ladder.theory.warnings.push_back(
        "the theory rungs are the paper's no-slip closed form (Mindlin K_T); the network rungs and the probe ran "
        "frictionless (K_T = 0, no rotations)");
  }
  // Each rung linearises the packing itself, so its time is what a user choosing it would pay.
  const std::pair<LadderModel, NetworkApproximation> approximations[] = {
      {LadderModel::affine, NetworkApproximation::affine},
      {LadderModel::local_particle, NetworkApproximation::local_particle},
      {LadderModel::local_pair, NetworkApproximation::local_pair}};
  for (const auto& [model, approximation] : approximations) {
    announce(model);
    const auto start = Clock::now();
    const ElasticTensor t = network_approximation(scene, approximation, rotations);
    add(model, t.bulk, t.shear, seconds_since(start));
  }

  announce(LadderModel::linear_response);
  const auto start = Clock::now();
  LinearResponseOptions linear = options.linear;
  linear.rotations = rotations;
  try {
    ladder.linear = linear_response(scene, linear);
    add(LadderModel::linear_response, ladder.linear.elastic.bulk, ladder.linear.elastic.shear, seconds_since(start));
  } catch (const InvalidArgument& error) {
    // The other rungs still stand: a solver that refuses (CG near isostaticity) is itself a finding.
    add(LadderModel::linear_response, NAN, NAN, seconds_since(start));
    ladder.rungs.back().failure = error.what();
  }

  announce(LadderModel::nonlinear);
  ladder.nonlinear = run_tensor_probe(scene, options.probe);
  add(LadderModel::nonlinear, ladder.nonlinear.elastic.bulk, ladder.nonlinear.elastic.shear, ladder.nonlinear.seconds);

  const LadderRung& reference = ladder.rungs.back();
  for (auto& rung : ladder.rungs) {
    rung.bulk_error = rung.bulk / reference.bulk - 1;
    rung.shear_error = rung.shear / reference.shear - 1;
  }
  return ladder;
}

}  // namespace granmod::dem
