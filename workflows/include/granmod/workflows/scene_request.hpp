#pragma once
// The grains a user asks for (issue 43): a material preset with overrides, and the sizes by
// kind with only the fields that kind uses. One reading for the command line (scene_flags in
// tools/granmod, flags "--size-ratio") and the Python module (keywords "size_ratio").
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/preparation_options.hpp"
#include "granmod/theory/size_moments.hpp"

namespace granmod::workflows {

struct SceneRequest {
  std::string material = "glass";                         // a preset of dem/materials.hpp
  std::optional<double> shear_modulus, poisson, density;  // Pa, -, kg/m^3: the preset's if not given
  std::string sizes = "identical";                        // identical, two, uniform, lognormal or file
  std::optional<double> diameter, size_ratio, large_fraction, size_width, size_truncation;
  std::optional<std::vector<double>> radii;  // m, one per sphere: sizes "file" (implied when given)
};

/// Sets the material and sizes the request names on `options` (with `radii`, the count too
/// unless `particles_given`). Throws dem::PreparationOptionError naming the field ("material",
/// "size_ratio", ...) for an unknown name, a value out of its range, or a field that the kind
/// of sizes does not use; the size fields' ranges are checked with the rest of the preparation
/// (dem::validate_preparation_options).
void apply_scene_request(const SceneRequest& request, dem::PreparationOptions& options, bool particles_given);

/// The sizes a request names, for the closed form (`predict --sizes`, Python predict(sizes=)):
/// the distribution (its fields' ranges checked) and its moments (theory/size_moments.hpp),
/// none for identical spheres. Throws dem::PreparationOptionError as apply_scene_request does.
struct RequestedSizes {
  dem::SizeDistribution distribution;
  std::optional<theory::ContactSizeMoments> moments;
};
RequestedSizes requested_sizes(const SceneRequest& request);

}  // namespace granmod::workflows
