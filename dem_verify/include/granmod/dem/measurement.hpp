#pragma once
// What a state is, measured (SPEC 5): data only, so that what reports or compares measures
// need not know the engine (measure.hpp measures one).
#include <cstddef>

#include "granmod/dem/vec3.hpp"
#include "granmod/stats/coordination.hpp"

namespace granmod::dem {

struct Measurement {
  Mat3 contact_stress;       // Pa, compression positive
  Mat3 kinetic_stress;       // Pa
  double pressure;           // tr(contact stress)/3, Pa
  double deviatoric_over_p;  // q/p with q = sqrt(3/2 s:s) of the contact stress
  double solid_fraction;
  std::size_t contacts;
  double mean_normal_force;  // N
  /// Largest |net contact force| on a backbone particle over the mean contact force. Rattlers
  /// (fewer than 2 force-carrying contacts with friction, 4 without, removed iteratively) are
  /// not part of the network and are reported apart: they creep and carry no stress.
  double unbalanced_force_ratio;
  double unbalanced_torque_ratio;   // largest |net torque| / (mean force x radius), backbone
  double rattler_unbalanced_ratio;  // the same force ratio over the rattlers
  stats::CoordinationStats coordination;
};

/// Pressure-normalised von Mises measure of a stress tensor: sqrt(3/2 s:s) / p.
double deviatoric_ratio(const Mat3& stress);

}  // namespace granmod::dem
