#pragma once
// What `granmod fit-forces` computes from a force sample (every model fitted, the best by AIC,
// the exponential tail, the stiffness factors) and its JSON document, shared by the command and
// the Python module. The callers add the source of the forces and their "parameters".
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "granmod/stats/force_sample.hpp"
#include "granmod/stats/goodness.hpp"

namespace granmod::workflows {

struct ForceFitReport {
  std::vector<stats::ModelFit> fits;
  std::optional<std::size_t> best;  // by AIC, among the fits within range; none if none is
  std::optional<stats::TailFit> tail;
  std::vector<std::string> warnings;
  double sample_factor = 0.0;  // <f^1/3> of the sample itself
};

/// `forces` are the sample's raw values (zeros included), for the sample's own stiffness factor.
ForceFitReport fit_force_sample(const stats::ForceSample& sample, std::span<const double> forces,
                                std::span<const stats::Family> families, const stats::BootstrapOptions& bootstrap,
                                double tail_min);

nlohmann::ordered_json force_fit_json(const stats::ForceSample& sample, const ForceFitReport& report);

}  // namespace granmod::workflows
