#pragma once
// Grain material of identical elastic spheres (SPEC 1). Validated once, where it is made.

namespace granmod::theory {

class Material {
 public:
  /// shear_modulus in Pa (> 0), poisson_ratio in (-1, 0.5), diameter in m (> 0); all finite.
  /// Throws granmod::InvalidArgument naming the parameter and its allowed range.
  Material(double shear_modulus, double poisson_ratio, double diameter);

  /// The paper's glass spheres: mu = 29 GPa, nu = 0.2, d = 0.2 mm.
  static Material glass();

  double shear_modulus() const { return shear_modulus_; }  // mu, Pa
  double poisson_ratio() const { return poisson_ratio_; }  // nu
  double diameter() const { return diameter_; }            // d, m

 private:
  double shear_modulus_;
  double poisson_ratio_;
  double diameter_;
};

}  // namespace granmod::theory
