#pragma once
// Named grain materials (issue 43): the paper's glass, the default, and common others, each with
// its source. A preset's diameter is the paper's 0.2 mm: the scene's sizes (sizes.hpp) set it.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "granmod/dem/scene.hpp"

namespace granmod::dem {

struct MaterialPreset {
  std::string name;
  GrainMaterial material;
  std::string source;  // where the constants come from
};

/// glass (the paper's), steel, quartz, in that order.
std::vector<MaterialPreset> material_presets();
std::optional<MaterialPreset> material_preset(std::string_view name);
/// "glass, steel, quartz": for errors and help.
std::string material_preset_names();

/// The preset whose constants these are (shear modulus, Poisson ratio, density equal), if any.
std::optional<std::string> preset_name_of(const GrainMaterial& material);

}  // namespace granmod::dem
