#include "granmod/dem/materials.hpp"

namespace granmod::dem {
namespace {

// From Young's modulus E and Poisson's ratio nu: mu = E / (2 (1 + nu)) (isotropic solid).
GrainMaterial from_young(double young, double poisson, double density) {
  return {theory::Material(young / (2 * (1 + poisson)), poisson, 2e-4), density};
}

// From the bulk modulus K and shear modulus mu: nu = (3K - 2mu) / (2 (3K + mu)).
GrainMaterial from_bulk_and_shear(double bulk, double shear, double density) {
  return {theory::Material(shear, (3 * bulk - 2 * shear) / (2 * (3 * bulk + shear)), 2e-4), density};
}

}  // namespace

std::vector<MaterialPreset> material_presets() {
  return {
      {"glass", GrainMaterial{},
       "the paper's glass beads (mu 29 GPa, nu 0.2; SPEC 1); density 2500 kg/m^3, soda-lime glass (not in the "
       "paper)"},
      {"steel", from_young(210e9, 0.30, 7850.0),
       "carbon steel, E 210 GPa, nu 0.30, 7850 kg/m^3 (M. F. Ashby and D. R. H. Jones, Engineering Materials 1, "
       "4th ed., 2012, ch. 3): mu = E / 2(1 + nu) = 80.8 GPa"},
      {"quartz", from_bulk_and_shear(36.6e9, 45.0e9, 2650.0),
       "alpha quartz, isotropic aggregate K 36.6 GPa, mu 45.0 GPa, 2650 kg/m^3 (G. Mavko, T. Mukerji and "
       "J. Dvorkin, The Rock Physics Handbook, 2nd ed., 2009, table 7.1): nu = 0.064"},
  };
}

std::optional<MaterialPreset> material_preset(std::string_view name) {
  for (auto& preset : material_presets()) {
    if (preset.name == name) return preset;
  }
  return std::nullopt;
}

std::string material_preset_names() {
  std::string names;
  for (const auto& preset : material_presets()) {
    if (!names.empty()) names.append(", ");
    names.append(preset.name);
  }
  return names;
}

std::optional<std::string> preset_name_of(const GrainMaterial& material) {
  for (const auto& preset : material_presets()) {
    const GrainMaterial& m = preset.material;
    if (m.elastic.shear_modulus() == material.elastic.shear_modulus() &&
        m.elastic.poisson_ratio() == material.elastic.poisson_ratio() && m.density == material.density)
      return preset.name;
  }
  return std::nullopt;
}

}  // namespace granmod::dem
