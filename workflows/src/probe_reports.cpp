#include "granmod/workflows/probe_reports.hpp"

#include <cmath>

#include "granmod/base/errors.hpp"

namespace granmod::workflows {

using nlohmann::ordered_json;
using namespace granmod::dem;

namespace {

ordered_json matrix_json(const Mat3& m) {
  ordered_json rows = ordered_json::array();
  for (const auto& row : m.m) rows.push_back({row[0], row[1], row[2]});
  return rows;
}

ordered_json ratio_json(const stats::RatioMeasure& r) {
  return {{"mean_ratio", r.mean_ratio},
          {"ratio_of_sums", r.ratio_of_sums},
          {"used", r.used},
          {"left_out", r.left_out},
          {"floor", r.floor}};
}

}  // namespace

ordered_json tensor_json(const ElasticTensor& t) {
  ordered_json rows = ordered_json::array();
  for (const auto& row : t.stiffness) rows.push_back(row);
  return rows;
}

// What the linear-response solver saw (null where a solver does not measure it).
ordered_json linear_diagnostics_json(const LinearResponse& r) {
  return {{"solver", r.solver},
          {"degrees_of_freedom", r.degrees_of_freedom},
          {"contacts_used", r.contacts_used},
          {"rattlers_removed", r.rattlers},
          {"residual", r.residual},
          {"floppy_modes", optional_json(r.floppy_modes)},
          {"negative_modes", optional_json(r.negative_modes)},
          {"negative_modes_excited", optional_json(r.negative_modes_excited)},
          {"negative_work_fraction", optional_json(r.negative_work_fraction)},
          {"unstable", r.unstable},
          {"condition_estimate", optional_json(r.condition_estimate)},
          {"iterations", optional_json(r.iterations)},
          {"refinements", optional_json(r.refinements)},
          {"factor_nonzeros", optional_json(r.factor_nonzeros)},
          {"factor_flops", optional_json(r.factor_flops)},
          {"factor_peak_bytes", optional_json(r.factor_peak_bytes)},
          {"peak_memory_bytes", r.peak_memory_bytes},
          {"preconditioner_shift", optional_json(r.preconditioner_shift)},
          {"lu_nonzeros", optional_json(r.lu_nonzeros)},
          {"lu_flops", optional_json(r.lu_flops)},
          {"ordering", optional_json(r.ordering)},
          {"stage_seconds",
           {{"assemble", r.stages.assemble},
            {"order", r.stages.order},
            {"factor", r.stages.factor},
            {"solve", r.stages.solve}}},
          {"warnings", r.warnings}};
}

ordered_json linear_response_json(const LinearResponse& r) {
  ordered_json out = {{"bulk", r.elastic.bulk},
                      {"shear_iso", r.elastic.shear},
                      {"shear_12", r.elastic.shear_12},
                      {"stiffness_voigt", tensor_json(r.elastic)},
                      {"voigt_order", voigt_order}};
  out.update(linear_diagnostics_json(r));
  return out;
}

ordered_json stage_json(const ProbeStage& stage) {
  return {{"steps", stage.steps}, {"seconds", stage.seconds}, {"converged", stage.converged}};
}

ordered_json tensor_probe_json(const TensorProbeResult& t) {
  ordered_json strain = ordered_json::array(), stages = ordered_json::array();
  for (std::size_t k = 0; k < 6; ++k) {
    strain.push_back(t.strain[k]);
    ordered_json stage = {{"forward", stage_json(t.forward[k])}};
    if (t.reverse[k]) stage["reverse"] = stage_json(*t.reverse[k]);
    stages.push_back(stage);
  }
  return {{"bulk", t.elastic.bulk},
          {"shear_iso", t.elastic.shear},
          {"shear_12", t.elastic.shear_12},
          {"stiffness_voigt", tensor_json(t.elastic)},
          {"voigt_order", voigt_order},
          {"strain", strain},
          {"stages", stages},
          {"seconds", t.seconds},
          {"converged", t.converged},
          {"friction", t.friction_model}};
}

ordered_json probe_json(const ProbeResult& result) {
  const auto& z = result.irreversibility;
  const bool converged =
      result.forward.converged && result.backward.converged && (!result.reverse || result.reverse->converged);
  return {{result.mode == ProbeMode::volume ? "bulk" : "shear_12", result.modulus},
          {"modulus", result.modulus},
          {"modulus_kind", result.mode == ProbeMode::volume ? "bulk (dsigma_kk/3)/de" : "shear dsigma_12/dgamma_12"},
          {"central_modulus", result.central_modulus ? ordered_json(*result.central_modulus) : ordered_json(nullptr)},
          {"mode", result.mode == ProbeMode::volume ? "volume" : "shear"},
          {"strain", result.strain},
          {"stress",
           {{"R", matrix_json(result.reference.stress)},
            {"F", matrix_json(result.forward.stress)},
            {"B", matrix_json(result.backward.stress)}}},
          {"zeta", ratio_json(z.zeta)},
          {"chi", ratio_json(z.chi)},
          {"contacts",
           {{"reference", z.reference},
            {"matched", z.matched},
            {"left_out", z.zeta.left_out},
            {"gained", z.gained},
            {"lost", z.lost}}},
          {"steps",
           {{"F", result.forward.steps},
            {"B", result.backward.steps},
            {"reverse", result.reverse ? ordered_json(result.reverse->steps) : ordered_json(nullptr)}}},
          {"seconds",
           {{"F", result.forward.seconds},
            {"B", result.backward.seconds},
            {"reverse", result.reverse ? ordered_json(result.reverse->seconds) : ordered_json(nullptr)}}},
          {"converged", converged},
          {"reference",
           {{"pressure", result.reference_measurement.pressure},
            {"Z", result.reference_measurement.coordination.z},
            {"Z_star", result.reference_measurement.coordination.z_star},
            {"phi", result.reference_measurement.solid_fraction}}}};
}

std::string fitted_family_name(const PackingTheory& theory) {
  return theory.fitted_family ? std::string(stats::to_string(*theory.fitted_family)) : std::string();
}

ordered_json ladder_json(const Ladder& ladder, std::size_t particles) {
  const auto& m = ladder.theory.measurement;
  ordered_json rungs = ordered_json::array();
  for (const auto& r : ladder.rungs) {
    rungs.push_back({{"model", to_string(r.model)},
                     {"bulk", r.bulk},
                     {"shear_iso", r.shear},
                     {"seconds", r.seconds},
                     {"relative_error", {{"bulk", r.bulk_error}, {"shear_iso", r.shear_error}}}});
    if (!r.failure.empty()) rungs.back()["failure"] = r.failure;
  }
  return {{"ladder", rungs},
          {"packing",
           {{"particles", particles},
            {"pressure", m.pressure},
            {"phi", m.solid_fraction},
            {"Z", m.coordination.z},
            {"Z_star", m.coordination.z_star},
            {"rattler_fraction", m.coordination.rattler_fraction}}},
          {"theory",
           {{"fitted_family", fitted_family_name(ladder.theory)},
            {"fitted_stiffness_factor", ladder.theory.fitted_stiffness_factor},
            {"sample_stiffness_factor", ladder.theory.sample_stiffness_factor},
            {"size_factor", ladder.theory.exponential.size_factor},
            {"warnings", ladder.theory.warnings}}},
          {"linear_response", linear_diagnostics_json(ladder.linear)},
          {"nonlinear", tensor_probe_json(ladder.nonlinear)}};
}

std::string contact_ratios_csv(const stats::Irreversibility& irreversibility) {
  std::string csv = "first_id,second_id,zeta_ratio,chi_ratio\n";
  const auto cell = [](double value) { return std::isnan(value) ? std::string() : format_number(value); };
  for (const auto& c : irreversibility.contacts) {
    csv += std::to_string(c.first) + ',' + std::to_string(c.second) + ',' + cell(c.zeta) + ',' + cell(c.chi) + '\n';
  }
  return csv;
}

}  // namespace granmod::workflows
