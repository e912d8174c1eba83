#pragma once
// Measuring an engine's state (SPEC 5) into a Measurement (measurement.hpp): stress (contact and
// kinetic parts), pressure, deviatoric ratio, balance over the force-carrying backbone,
// coordination with and without rattlers.
#include <vector>

#include "granmod/dem/engine.hpp"
#include "granmod/dem/measurement.hpp"
#include "granmod/dem/state_measures.hpp"
#include "granmod/stats/coordination.hpp"

namespace granmod::dem {

/// Affine bulk modulus of the contact network as it stands, without its O(p) terms (SPEC 7):
/// sum K_N l^2 / (9 V), Pa. An upper bound on the relaxed stiffness, so steps sized with it
/// undershoot rather than overshoot.
template <class Model>
double affine_bulk_modulus(const Engine<Model>& engine) {
  const auto pair = theory::identical_spheres(engine.scene().material.elastic);
  double sum = 0.0;
  for (const auto& c : contacts(engine)) {
    const auto& radius = engine.particles().radius;
    sum += theory::normal_stiffness(theory::with_radii(pair, radius[c.first], radius[c.second]), c.overlap) *
           norm_squared(c.branch);
  }
  return sum / (9 * engine.scene().cell.volume());
}

/// The engine's state and its contacts, as a packing file records them.
template <class Model>
MeasuredScene measured(const Engine<Model>& engine) {
  return {engine.snapshot(), contacts(engine)};
}

/// A scene as an engine under the law its friction implies holds it (contact_model.hpp:
/// law_for_friction), with its contacts.
MeasuredScene measure_scene(const Scene& scene);

template <class Model>
Measurement measure(const Engine<Model>& engine) {
  Measurement m{};
  m.contact_stress = contact_stress(engine);
  m.kinetic_stress = kinetic_stress(engine);
  m.pressure = m.contact_stress.trace() / 3;
  m.deviatoric_over_p = deviatoric_ratio(m.contact_stress);
  m.solid_fraction = solid_fraction(engine);
  // Called every few steps near balance (relax.hpp): only what the measures read, no records.
  std::vector<stats::ContactPair> pairs;
  double total = 0.0;
  engine.visit_contacts([&](std::uint32_t first, std::uint32_t second, double normal_force) {
    pairs.push_back({first, second, normal_force});
    total += normal_force;
  });
  m.contacts = pairs.size();
  m.mean_normal_force = pairs.empty() ? 0.0 : total / static_cast<double>(pairs.size());
  stats::CoordinationOptions options;
  options.friction = Model::tangential ? stats::ContactFriction::frictional : stats::ContactFriction::frictionless;
  m.coordination = stats::coordination(engine.particles().size(), pairs, options);
  double backbone = 0.0, rattler = 0.0, torque = 0.0;
  const auto& radius = engine.particles().radius;
  for (std::size_t i = 0; i < engine.particles().size(); ++i) {
    const double f = norm(engine.forces()[i]);
    if (m.coordination.is_rattler[i]) {
      rattler = std::max(rattler, f);
    } else {
      backbone = std::max(backbone, f);
      if constexpr (Model::tangential) torque = std::max(torque, norm(engine.torques()[i]) / radius[i]);
    }
  }
  const double scale = m.mean_normal_force > 0 ? m.mean_normal_force : INFINITY;
  m.unbalanced_force_ratio = backbone / scale;
  m.unbalanced_torque_ratio = torque / scale;
  m.rattler_unbalanced_ratio = rattler / scale;
  return m;
}

}  // namespace granmod::dem
