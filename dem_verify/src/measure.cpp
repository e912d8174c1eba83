#include "granmod/dem/measure.hpp"
#include "granmod/dem/relax.hpp"

namespace granmod::dem {

MeasuredScene measure_scene(const Scene& scene) {
  return with_law(law_for_friction(scene.contact.friction),
                  [&](auto model) { return measured(Engine<decltype(model)>(scene, {})); });
}

double deviatoric_ratio(const Mat3& stress) {
  const double p = stress.trace() / 3;
  double ss = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      const double s = stress.m[a][b] - (a == b ? p : 0.0);
      ss += s * s;
    }
  }
  return p != 0.0 ? std::sqrt(1.5 * ss) / std::abs(p) : INFINITY;
}

bool backbone_balanced(const Measurement& m, double tolerance) {
  return m.coordination.rattler_fraction < 0.5 && m.unbalanced_force_ratio <= tolerance &&
         m.unbalanced_torque_ratio <= tolerance && m.rattler_unbalanced_ratio <= 100 * tolerance;
}

}  // namespace granmod::dem
