#pragma once
// Coordination statistics of a contact network (SPEC 5): Z over every particle, Z* without
// rattlers (removed iteratively), the rattler fraction and the distribution of contact numbers.
#include <cstddef>
#include <span>
#include <vector>

namespace granmod::stats {

struct ContactPair {
  std::size_t first;
  std::size_t second;
  double normal_force;  // contacts with force <= force_threshold carry nothing
};

/// A particle is a rattler when it has fewer than `min_contacts` force-carrying contacts with
/// non-rattlers: 2 with friction, 4 without (SPEC 5).
enum class ContactFriction { frictional, frictionless };

struct CoordinationOptions {
  ContactFriction friction = ContactFriction::frictional;
  double force_threshold = 0.0;  // N; contacts at or below it are not force-carrying
};

struct ContactNumberDistribution {
  std::vector<double> probability;  // probability[z]: fraction of the particles with z contacts
  double mean;
  double rms_deviation;  // sqrt(<(z - mean)^2>)
};

struct CoordinationStats {
  std::size_t particles;
  std::size_t force_carrying_contacts;
  double z;  // 2 contacts / particles
  std::size_t rattlers;
  double rattler_fraction;  // x0
  double z_star;            // 2 contacts among non-rattlers / non-rattlers (0 if none are left)
  std::size_t min_contacts;
  ContactNumberDistribution all_particles;
  ContactNumberDistribution without_rattlers;  // empty probability when every particle rattles
  std::vector<bool> is_rattler;
};

/// Throws granmod::InvalidArgument for no particles, an index out of range, a particle in
/// contact with itself, or a force that is NaN.
CoordinationStats coordination(std::size_t particle_count, std::span<const ContactPair> contacts,
                               const CoordinationOptions& options = {});

}  // namespace granmod::stats
