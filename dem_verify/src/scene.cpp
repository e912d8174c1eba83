#include "granmod/dem/scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

#include "granmod/base/errors.hpp"
#include "granmod/theory/hertz_mindlin.hpp"

namespace granmod::dem {
namespace {

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void require_vectors_finite(const char* name, const std::vector<Vec3>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!finite(values[i]))
      throw InvalidArgument(std::string(name) + " of particle " + std::to_string(i) + " is not finite");
  }
}

void require_in_closed_range(const char* name, double value, double low, double high) {
  if (!(value >= low && value <= high)) {
    throw InvalidArgument(std::string(name) + " must be in [" + format_number(low) + ", " + format_number(high) +
                          "], got " + format_number(value));
  }
}

}  // namespace

void validate_contact_parameters(const ContactParameters& contact) {
  // SPEC 1: mu_f >= 0 (a negative one would flip the stored springs); viscous damping as a
  // fraction of critical; local damping removes less than the whole force.
  require_in_closed_range("friction", contact.friction, 0.0, 100.0);
  require_in_closed_range("normal damping ratio", contact.normal_damping_ratio, 0.0, 1.0);
  require_in_closed_range("tangential damping ratio", contact.tangential_damping_ratio, 0.0, 1.0);
  if (!(contact.local_damping >= 0.0 && contact.local_damping < 1.0)) {
    throw InvalidArgument("local damping must be in [0, 1), got " + format_number(contact.local_damping));
  }
}

void validate_scene(const Scene& scene) {
  const Particles& p = scene.particles;
  const std::size_t n = p.size();
  if (n == 0) throw InvalidArgument("the scene has no particles");
  if (p.velocity.size() != n || p.angular_velocity.size() != n || p.radius.size() != n ||
      (!p.id.empty() && p.id.size() != n)) {
    throw InvalidArgument("particle arrays have different lengths");
  }
  require_vectors_finite("position", p.position);
  require_vectors_finite("velocity", p.velocity);
  require_vectors_finite("angular velocity", p.angular_velocity);
  for (std::size_t i = 0; i < n; ++i) {
    // A nanometre to a kilometre: past either end the masses (r^3) and Hertz stiffnesses
    // underflow or overflow in double precision long before the physics stops applying.
    if (!(p.radius[i] >= smallest_radius && p.radius[i] <= largest_radius)) {
      throw InvalidArgument("radius of particle " + std::to_string(i) + " must be in [" +
                            format_number(smallest_radius) + ", " + format_number(largest_radius) + "] m, got " +
                            format_number(p.radius[i]));
    }
  }
  std::unordered_set<std::uint64_t> ids(p.id.begin(), p.id.end());
  if (ids.size() != p.id.size()) throw InvalidArgument("particle ids are not distinct");

  validate_contact_parameters(scene.contact);
  require_positive("grain density (kg/m^3)", scene.material.density);

  for (std::size_t c = 0; c < scene.history.size(); ++c) {
    const ContactHistory& h = scene.history[c];
    if (h.first >= n || h.second >= n) {
      throw InvalidArgument("contact " + std::to_string(c) + " names particle " +
                            std::to_string(h.first >= n ? h.first : h.second) + ", the particles are 0.." +
                            std::to_string(n - 1));
    }
    if (h.first == h.second) {
      throw InvalidArgument("contact " + std::to_string(c) + " names particle " + std::to_string(h.first) + " twice");
    }
    if (!finite(h.tangential_force))
      throw InvalidArgument("tangential force of contact " + std::to_string(c) + " is not finite");
    // A spring belongs to a touching pair, and a static one holds at most mu_f P (SPEC 1); the
    // bound is max(mu_f, 1) P so that a state advanced without the Coulomb cap still reads.
    const Vec3 branch = scene.cell.minimum_image(p.position[h.second] - p.position[h.first]);
    const double overlap = p.radius[h.first] + p.radius[h.second] - norm(branch);
    if (!(overlap > 0)) {
      throw InvalidArgument("contact " + std::to_string(c) + ": particles " + std::to_string(h.first) + " and " +
                            std::to_string(h.second) + " do not touch (gap " + format_number(-overlap) +
                            " m), so they carry no spring");
    }
    const double normal = theory::normal_force(
        theory::with_radii(theory::identical_spheres(scene.material.elastic), p.radius[h.first], p.radius[h.second]),
        overlap);
    const double bound = std::max(scene.contact.friction, 1.0) * normal * (1 + 1e-6);
    if (!(norm(h.tangential_force) <= bound)) {
      throw InvalidArgument("contact " + std::to_string(c) + ": tangential spring " +
                            format_number(norm(h.tangential_force)) +
                            " N is more than max(mu_f, 1) x its Hertz normal force (" + format_number(bound) + " N)");
    }
  }
}

}  // namespace granmod::dem
