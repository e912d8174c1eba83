#include "granmod/workflows/modes_report.hpp"

#include <cmath>

namespace granmod::workflows {

using nlohmann::ordered_json;

namespace {

// A count the rank gives is null where the QR did not run (RigidityOptions::rank).
ordered_json ranked_json(bool ranked, std::size_t count) {
  return ranked ? ordered_json(count) : ordered_json(nullptr);
}

}  // namespace

ordered_json rigidity_counts_json(const dem::RigidityCounts& c) {
  return {{"particles", c.particles},
          {"contacts", c.contacts},
          {"sliding_contacts", c.sliding_contacts},
          {"z", c.z},
          {"degrees_of_freedom", c.degrees_of_freedom},
          {"constraints", c.constraints},
          {"rank", ranked_json(c.ranked, c.rank)},
          {"mechanisms", ranked_json(c.ranked, c.mechanisms)},
          {"self_stresses", ranked_json(c.ranked, c.self_stresses)},
          {"maxwell_count", c.maxwell_count},
          {"rank_tolerance", c.ranked ? ordered_json(c.tolerance_used) : ordered_json(nullptr)},
          // JSON has no infinity: a network with no constraint has no pivot.
          {"smallest_pivot", std::isfinite(c.smallest_pivot) ? ordered_json(c.smallest_pivot) : ordered_json(nullptr)}};
}

ordered_json rigidity_json(const dem::RigidityReport& r) {
  const auto& m = r.mechanism_classes;
  return {{"law", to_string(r.law)},
          {"sliding_rule", r.sliding_rule},
          {"whole", rigidity_counts_json(r.whole)},
          {"backbone", rigidity_counts_json(r.backbone)},
          {"mechanisms_by_class",
           {{"on_rattlers", ranked_json(r.whole.ranked, m.on_rattlers)},
            {"rollers", m.rollers},
            {"other_single_particle", m.other_single_particle},
            {"extended", ranked_json(r.backbone.ranked, m.extended)}}},
          {"isostatic_z", r.isostatic_z},
          {"seconds", r.seconds}};
}

ordered_json modes_json(const dem::ModesReport& r) {
  ordered_json modes = ordered_json::array();
  for (const auto& m : r.modes)
    modes.push_back({{"omega2_rad2_per_s2", m.eigenvalue},
                     {"omega_rad_per_s", m.frequency},
                     {"participation_ratio", m.participation_ratio},
                     {"largest_particle_id", m.largest_particle},
                     {"largest_share", m.largest_share},
                     {"largest_particle_contacts", m.largest_particle_contacts}});
  return {{"law", to_string(r.law)},
          {"solver", r.solver},
          {"particles", r.particles},
          {"rattlers", r.rattlers},
          {"contacts", r.contacts},
          {"degrees_of_freedom", r.degrees_of_freedom},
          {"mean_diagonal_rad2_per_s2", r.mean_diagonal},
          {"shift_rad2_per_s2", r.shift},
          {"negative", r.negative},
          {"zero", r.zero},
          {"operator_applications", r.operator_applications},
          {"factorisations", r.factorisations},
          {"factor_nonzeros", r.factor_nonzeros},
          {"seconds", {{"assemble", r.seconds_assemble}, {"factor", r.seconds_factor}, {"eigen", r.seconds_eigen}}},
          {"modes", modes}};
}

ordered_json density_of_states_json(const dem::DensityOfStates& d) {
  return {{"method", d.method},
          {"degrees_of_freedom", d.degrees_of_freedom},
          {"omega_max_rad_per_s", d.omega_max},
          {"omega_resolution_rad_per_s", d.omega_resolution},
          {"omega_star_rad_per_s", std::isfinite(d.omega_star) ? ordered_json(d.omega_star) : ordered_json(nullptr)},
          {"negative_fraction", d.negative_fraction >= 0 ? ordered_json(d.negative_fraction) : ordered_json(nullptr)},
          {"matrix_products", d.matrix_products},
          {"lower_edge_rad2_per_s2", d.lower_edge},
          {"factorisations", d.factorisations},
          {"seconds", d.seconds},
          {"omega_rad_per_s", d.omega},
          {"density_s_per_rad", d.density},
          {"density_over_omega2_s3_per_rad3", d.density_over_omega2}};
}

}  // namespace granmod::workflows
