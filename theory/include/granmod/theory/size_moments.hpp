#pragma once
// The size statistics the average strain of unequal spheres needs (SPEC 9). Over the contacts
// c of the particles that Z counts, with l = (d_a + d_b) / 2 the branch length and
// R* = R_a R_b / (R_a + R_b) the pair's reduced radius, and over those particles:
//
//   p0       = Z phi <P l>_c / (pi <d^3>)                 (the virial stress, SPEC 9)
//   bulk_AS  = Z phi <K_N l^2>_c / (3 pi <d^3>),   shear_AS = Z phi <(2 K_N + 3 K_T) l^2>_c / (10 pi <d^3>)
//   K_N      = (6 E*^2 R* P)^(1/3)                         (Hertz, SPEC 9)
//
// With forces independent of the sizes (P of one law at every contact, the theory's
// assumption; measured in bench/README.md, "Unequal spheres in the theory") the force law
// factors out, and the moduli are those of identical spheres at the same Z, phi and p0 times
//
//   s = 4^(1/3) <R*^(1/3) l^2>_c / (<d^3>^(2/3) <l>_c^(1/3)),
//
// which is 1 for identical spheres of any diameter (whose moduli at fixed p0 do not depend on
// d). These relations are exact for the average strain; the paper's pair-fluctuation brackets
// are fitted to identical spheres, and granmod scales them by the same s (they keep their
// ratio to the average strain at that Z), which is a stated approximation, not a result.
#include <vector>

#include "granmod/theory/compensated_sum.hpp"

namespace granmod::theory {

struct ContactSizeMoments {
  double mean_cubed_diameter;       // <d^3> over the particles, m^3
  double mean_branch_length;        // <l>_c, m
  double mean_stiffness_lever;      // <R*^(1/3) l^2>_c, m^(7/3)
  double mean_cbrt_reduced_radius;  // <R*^(1/3)>_c, m^(1/3): <K_N>_c = (6 E*^2 P)^(1/3) this
  /// Identical spheres of diameter d (> 0).
  static ContactSizeMoments identical(double diameter);
  /// s above: unequal spheres' moduli over identical spheres' at the same Z, phi and p0.
  double size_factor() const;
  /// The mean normal force that carries p0: P = pi <d^3> p0 / (Z phi <l>_c), N.
  double mean_normal_force(double coordination, double solid_fraction, double pressure) const;
};

/// Sums over particles and contacts, each with a weight (1 for a packing's own; a model's
/// probabilities otherwise), into ContactSizeMoments.
class ContactSizeSums {
 public:
  void add_particle(double diameter, double weight = 1.0);
  void add_contact(double diameter_a, double diameter_b, double weight = 1.0);
  /// Throws granmod::InvalidArgument without a particle or a contact of positive weight.
  ContactSizeMoments moments() const;

 private:
  CompensatedSum particles_, cubes_, contacts_, lengths_, levers_, radii_;
};

/// One size of a size distribution: a diameter (m, > 0) and its number weight (>= 0).
struct SizeClass {
  double diameter;
  double weight;
};

/// The moments of a size distribution's packing, with the rule granmod states for which
/// spheres touch: a contact joins classes a and b with probability proportional to
/// n_a n_b l_ab^2 (the number of b-spheres in the shell a sphere a can touch grows as the
/// shell's area). It counts every sphere, where a packing's backbone sheds the small ones as
/// rattlers: against DEM backbones s is high by up to 1 % at size ratio 1.4, 4-5 % at 2, 10 %
/// at 3 (bench/README.md, "Unequal spheres in the theory"). Throws granmod::InvalidArgument for an empty list, a
/// diameter that is not positive and finite, or weights that are negative or sum to zero.
ContactSizeMoments contact_size_moments(const std::vector<SizeClass>& classes);

}  // namespace granmod::theory
