#include "granmod/workflows/force_fit_report.hpp"

#include "granmod/base/errors.hpp"
#include "granmod/theory/force_average.hpp"

namespace granmod::workflows {

using nlohmann::ordered_json;
using namespace granmod::stats;

ForceFitReport fit_force_sample(const ForceSample& sample, std::span<const double> forces,
                                std::span<const Family> families, const BootstrapOptions& bootstrap, double tail_min) {
  ForceFitReport report;
  report.fits = fit_models(sample, families, bootstrap);
  report.best = best_by_aic(report.fits);
  for (const auto& f : report.fits) {
    if (f.outside_range.empty()) continue;
    report.warnings.push_back(std::string(to_string(family_of(f.law))) + " fit outside its range (" + f.outside_range +
                              "): reported, not chosen");
  }
  if (!report.best) {
    report.warnings.push_back("no model's fit is within its range; use the sample's own stiffness factor");
  }
  try {
    report.tail = fit_exponential_tail(sample, tail_min);
  } catch (const granmod::InvalidArgument& error) {
    report.warnings.push_back(error.what());
  }
  if (sample.zero_count() > 0) {
    report.warnings.push_back(std::to_string(sample.zero_count()) + " zero force(s) left out of every fit");
  }
  report.sample_factor = theory::stiffness_factor_sample(forces);
  return report;
}

ordered_json force_fit_json(const ForceSample& sample, const ForceFitReport& report) {
  ordered_json models = ordered_json::array();
  for (const auto& f : report.fits) {
    ordered_json params = ordered_json::object();
    for (const auto& p : parameters(f.law)) params[p.name] = p.value;
    ordered_json ci = ordered_json::object();
    for (const auto& interval : f.intervals) ci[interval.name] = {interval.low, interval.high};
    models.push_back(
        {{"name", to_string(family_of(f.law))},
         {"params", params},
         {"loglik", f.log_likelihood},
         {"aic", f.aic},
         {"bic", f.bic},
         {"ks", {{"statistic", f.ks.statistic}, {"p_value", f.ks.p_value}}},
         {"ci", ci},
         {"bootstrap_replicas_used", f.bootstrap_replicas_used},
         {"stiffness_factor", stiffness_factor(f.law)},
         {"outside_range", f.outside_range.empty() ? ordered_json(nullptr) : ordered_json(f.outside_range)}});
  }
  const auto& tail = report.tail;
  return {
      {"n", sample.size()},
      {"n_zero", sample.zero_count()},
      {"mean", sample.mean_force()},
      {"models", models},
      {"best", report.best ? ordered_json(to_string(family_of(report.fits[*report.best].law))) : ordered_json(nullptr)},
      {"tail", tail ? ordered_json{{"beta", tail->beta},
                                   {"stderr", tail->standard_error},
                                   {"f_min", tail->f_min},
                                   {"n", tail->count}}
                    : ordered_json(nullptr)},
      {"stiffness_factor",
       {{"sample", report.sample_factor},
        {"best_model",
         report.best ? ordered_json(stiffness_factor(report.fits[*report.best].law)) : ordered_json(nullptr)},
        {"exponential", theory::stiffness_factor_exponential()}}},
      {"warnings", report.warnings}};
}

}  // namespace granmod::workflows
