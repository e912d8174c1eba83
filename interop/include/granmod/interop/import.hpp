#pragma once
// From what another code wrote to a granmod scene: the material and friction granmod's law
// needs (the files do not carry them), and the tangential springs a contact dump implies.
#include <cstddef>
#include <optional>

#include "granmod/dem/scene.hpp"
#include "granmod/interop/imported.hpp"
#include "granmod/theory/material.hpp"

namespace granmod::interop {

struct SceneChoices {
  theory::Material elastic = theory::Material::glass();
  /// kg/m^3; empty: the file's (one value for every particle), or 2500 where it has none.
  std::optional<double> density;
  double friction = 0.0;  // Coulomb mu_f of granmod's law for this packing
};

/// Throws granmod::InvalidArgument when the file's densities differ between particles and no
/// density is chosen (granmod's scenes have one grain material), or the choices are invalid.
dem::Scene scene_from(const ImportedParticles& imported, const SceneChoices& choices);

/// What setting springs from a contact dump found.
struct SpringReport {
  std::size_t entries = 0;       // rows read
  std::size_t touching = 0;      // distinct pairs that overlap in the scene
  std::size_t not_touching = 0;  // rows whose spheres do not overlap here (ignored)
  std::size_t duplicates = 0;    // a pair listed again (ignored; a conflicting force is an error)
  std::size_t springs = 0;       // tangential springs set from the dump's forces
  /// Springs above mu_f P (granmod's law caps them at the first force evaluation).
  std::size_t beyond_coulomb = 0;
  /// Largest |force column - granmod's Hertz force at the same overlap| over the mean Hertz
  /// force: the check that the material chosen is the one the dump was made with.
  double largest_normal_force_difference = 0.0;
};

/// Sets each touching pair's spring (scene.history) to the tangential force the dump measured
/// (p1 p2 p3 on patom1, projected on the contact's tangent plane); without force columns, or
/// with friction 0, no springs. Throws granmod::InvalidArgument "FILE:LINE: ..." for an id not
/// in the scene or a pair listed twice with different forces.
SpringReport set_springs(dem::Scene& scene, const ImportedContacts& contacts);

}  // namespace granmod::interop
