#pragma once
// The JSON documents of `granmod probe` (one probe, the six-component probe, the linear
// response, the ladder), shared by the command and the Python module so that both report the
// same keys. The callers add their own "parameters".
#include <nlohmann/json.hpp>
#include <optional>

#include "granmod/dem/ladder.hpp"
#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/probe.hpp"

namespace granmod::workflows {

inline constexpr const char* voigt_order = "11 22 33 23 13 12, engineering shear strains, compression positive";

template <class T>
nlohmann::ordered_json optional_json(const std::optional<T>& value) {
  return value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json tensor_json(const dem::ElasticTensor& t);
/// What the linear-response solver saw (null where a solver does not measure it).
nlohmann::ordered_json linear_diagnostics_json(const dem::LinearResponse& r);
/// The moduli, the tensor and the diagnostics of a linear response.
nlohmann::ordered_json linear_response_json(const dem::LinearResponse& r);
nlohmann::ordered_json tensor_probe_json(const dem::TensorProbeResult& t);
nlohmann::ordered_json probe_json(const dem::ProbeResult& result);
/// Each matched contact's ratios as CSV (`probe --contact-ratios`): first_id, second_id (the
/// particles' ids), zeta_ratio, chi_ratio; an empty cell below the measure's floor.
std::string contact_ratios_csv(const stats::Irreversibility& irreversibility);
/// The fitted family's name as the reports give it, "" when none fits.
std::string fitted_family_name(const dem::PackingTheory& theory);
nlohmann::ordered_json ladder_json(const dem::Ladder& ladder, std::size_t particles);

}  // namespace granmod::workflows
