#include "granmod/theory/material.hpp"

#include "granmod/base/errors.hpp"

namespace granmod::theory {

Material::Material(double shear_modulus, double poisson_ratio, double diameter)
    : shear_modulus_(shear_modulus), poisson_ratio_(poisson_ratio), diameter_(diameter) {
  require_positive("shear modulus (Pa)", shear_modulus);
  // Thermodynamic bounds of an isotropic solid: the bulk and shear moduli stay positive.
  require_in_open_interval("Poisson ratio", poisson_ratio, -1.0, 0.5, "(-1, 0.5)");
  require_positive("diameter (m)", diameter);
}

Material Material::glass() { return Material(29.0e9, 0.2, 0.2e-3); }

}  // namespace granmod::theory
