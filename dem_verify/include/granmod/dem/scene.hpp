#pragma once
// What a DEM scene is made of: grains (material and density), contact parameters, particles
// (structure of arrays) and the periodic cell. Plain data; the engine owns the dynamics.
#include <cstdint>
#include <vector>

#include "granmod/dem/cell.hpp"
#include "granmod/theory/hertz_mindlin.hpp"
#include "granmod/theory/material.hpp"

namespace granmod::dem {

struct GrainMaterial {
  theory::Material elastic = theory::Material::glass();
  double density = 2500.0;  // kg/m^3 (SPEC: not in the paper)
};

/// Contact parameters that a scene may change between stages (preparation, probe).
struct ContactParameters {
  double friction = 0.0;  // Coulomb coefficient mu_f (ignored by laws without sliding)
  /// Viscous damping as a fraction of critical, normal and tangential: c = 2 ratio sqrt(m* K).
  /// 0 for none (the default; relaxation uses FIRE, which needs no damping).
  double normal_damping_ratio = 0.0;
  double tangential_damping_ratio = 0.0;
  /// Local (Cundall) damping alpha in [0, 1): each force and torque component is reduced by
  /// alpha |F| against the velocity in the integrator only; measured forces stay undamped.
  double local_damping = 0.0;
};

struct Particles {
  std::vector<Vec3> position;          // m
  std::vector<Vec3> velocity;          // m/s
  std::vector<Vec3> angular_velocity;  // rad/s
  std::vector<double> radius;          // m
  /// Stable identity of each particle: the engine stores particles in spatial order for cache
  /// locality, so the index of a particle may differ between the input and the output; its id
  /// does not.
  std::vector<std::uint64_t> id;

  std::size_t size() const { return position.size(); }
  void resize(std::size_t n) {
    const std::size_t old = id.size();
    position.resize(n);
    velocity.resize(n);
    angular_velocity.resize(n);
    radius.resize(n);
    id.resize(n);
    for (std::size_t i = old; i < n; ++i) id[i] = i;
  }
};

/// A contact's history: the tangential force it carries (incremental Mindlin, SPEC 1).
struct ContactHistory {
  std::uint32_t first;
  std::uint32_t second;
  Vec3 tangential_force;  // N, exerted by `first` on `second`
};

struct Scene {
  Cell cell = Cell::cube(1.0);
  GrainMaterial material;
  ContactParameters contact;
  Particles particles;
  std::vector<ContactHistory> history;  // to restore springs when a scene is loaded
};

/// The radii a scene may hold, m.
inline constexpr double smallest_radius = 1e-9;
inline constexpr double largest_radius = 1e3;

/// Throws granmod::InvalidArgument naming the first field that no scene may hold: particle
/// arrays of different lengths or none, a non-finite position, velocity or angular velocity, a
/// radius outside [smallest_radius, largest_radius], an id given twice, contact parameters outside their
/// ranges (friction in [0, 100], damping ratios in [0, 1], local damping in [0, 1)), a contact
/// history naming a particle beyond the count or one particle twice, or a non-finite spring.
/// Readers of files and bindings call it on what they were given; the engine trusts it.
void validate_scene(const Scene& scene);
/// The contact-parameter part of validate_scene.
void validate_contact_parameters(const ContactParameters& contact);

}  // namespace granmod::dem
