#pragma once
// From a packing's Z, phi and p0 to its predicted moduli (SPEC 2-4): mean force, averaged
// contact stiffnesses, average-strain and pair-fluctuation moduli, and their normalised forms.
#include <optional>
#include <string>
#include <vector>

#include "granmod/theory/effective_medium.hpp"
#include "granmod/theory/fluctuation.hpp"
#include "granmod/theory/force_average.hpp"
#include "granmod/theory/material.hpp"
#include "granmod/theory/size_moments.hpp"

namespace granmod::theory {

/// Which particles the coordination number counts (SPEC 3).
enum class CoordinationCount {
  every_particle,    // Z over all particles; p0 = Z phi Pbar / (pi d^2) as written
  without_rattlers,  // Z* over the force-carrying particles; phi becomes phi (1 - x0)
};

/// A packing's state as the theory sees it. The two factories make the caller say which
/// coordination number they pass, so Z and Z* are never mixed silently.
class PackingState {
 public:
  /// Z (> 0) counts every particle, rattlers included; phi in (0, 1).
  static PackingState counting_every_particle(double coordination, double solid_fraction);
  /// Z* (> 0) counts only the non-rattlers, a fraction 1 - x0 of the particles; x0 in [0, 1).
  static PackingState excluding_rattlers(double coordination, double solid_fraction, double rattler_fraction);

  double coordination() const { return coordination_; }
  double solid_fraction() const { return solid_fraction_; }
  double rattler_fraction() const { return rattler_fraction_; }
  CoordinationCount count() const { return count_; }
  /// The solid fraction of the particles that `coordination` counts: phi or phi (1 - x0).
  double contact_solid_fraction() const { return solid_fraction_ * (1.0 - rattler_fraction_); }

 private:
  PackingState(double coordination, double solid_fraction, double rattler_fraction, CoordinationCount count);
  double coordination_;
  double solid_fraction_;
  double rattler_fraction_;
  CoordinationCount count_;
};

/// Mean normal contact force Pbar = pi d^2 p0 / (Z phi) (SPEC 3), N.
double mean_normal_force(const PackingState& packing, double diameter, double pressure);

struct PredictionRequest {
  Material material = Material::glass();
  PackingState packing = PackingState::counting_every_particle(6.0, 0.64);
  double pressure = 1.0e5;  // p0, Pa
  ForceAverage forces = ForceAverage::exponential();
  BulkBracket bulk_bracket = BulkBracket::corrected;
  Extrapolation extrapolation = Extrapolation::refuse;
  /// Unequal spheres (size_moments.hpp): the moduli of identical spheres times the size factor,
  /// the contact means (force, stiffnesses) over these contacts. None: identical spheres of
  /// the material's diameter, computed as SPEC 2-4 write them.
  std::optional<ContactSizeMoments> sizes;
};

/// Moduli over phi K_N / (pi d), as the paper plots them, and over the average-strain values.
struct NormalisedModuli {
  Moduli<double> average_strain;  // over phi K_N / (pi d): Z/3 and Z (2 + 3 K_T/K_N) / 10
  Moduli<double> fluctuation;     // over phi K_N / (pi d)
  Moduli<double> fluctuation_over_average_strain;
};

struct Prediction {
  double mean_normal_force;     // Pbar, N
  double normal_stiffness;      // <K_N>, N/m, averaged over the force law
  double tangential_stiffness;  // <K_T>, N/m
  double modulus_scale;         // phi (1 - x0) <K_N> / (pi d), Pa: what `normalised` divides by
                                // (for unequal spheres identical spheres' times size_factor)
  double size_factor;           // s of size_moments.hpp; 1 for identical spheres
  Moduli<double> average_strain;
  Moduli<double> fluctuation;
  NormalisedModuli normalised;
  std::vector<std::string> warnings;
};

/// Throws granmod::InvalidArgument for p0 not in (0, inf) or Z outside [4, 22/3] without
/// Extrapolation::allow.
Prediction predict(const PredictionRequest& request);

}  // namespace granmod::theory
