#include "granmod/theory/size_moments.hpp"

#include <cmath>
#include <numbers>

#include "granmod/base/errors.hpp"

namespace granmod::theory {

ContactSizeMoments ContactSizeMoments::identical(double diameter) {
  require_positive("diameter (m)", diameter);
  const double cbrt_reduced_radius = std::cbrt(diameter / 4);
  return {diameter * diameter * diameter, diameter, cbrt_reduced_radius * diameter * diameter, cbrt_reduced_radius};
}

double ContactSizeMoments::size_factor() const {
  return std::cbrt(4.0) * mean_stiffness_lever /
         (std::cbrt(mean_cubed_diameter * mean_cubed_diameter) * std::cbrt(mean_branch_length));
}

double ContactSizeMoments::mean_normal_force(double coordination, double solid_fraction, double pressure) const {
  require_positive("pressure p0 (Pa)", pressure);
  return std::numbers::pi * mean_cubed_diameter * pressure / (coordination * solid_fraction * mean_branch_length);
}

namespace {

void require_weight(double weight) {
  if (!(std::isfinite(weight) && weight >= 0)) {
    throw InvalidArgument("size weight must be finite and >= 0, got " + format_number(weight));
  }
}

}  // namespace

void ContactSizeSums::add_particle(double diameter, double weight) {
  require_positive("diameter (m)", diameter);
  require_weight(weight);
  particles_.add(weight);
  cubes_.add(weight * diameter * diameter * diameter);
}

void ContactSizeSums::add_contact(double diameter_a, double diameter_b, double weight) {
  require_positive("diameter (m)", diameter_a);
  require_positive("diameter (m)", diameter_b);
  require_weight(weight);
  const double length = (diameter_a + diameter_b) / 2;
  const double cbrt_reduced_radius = std::cbrt(diameter_a * diameter_b / (2 * (diameter_a + diameter_b)));
  contacts_.add(weight);
  lengths_.add(weight * length);
  levers_.add(weight * cbrt_reduced_radius * length * length);
  radii_.add(weight * cbrt_reduced_radius);
}

ContactSizeMoments ContactSizeSums::moments() const {
  const double particles = particles_.value(), contacts = contacts_.value();
  if (!(particles > 0)) throw InvalidArgument("size moments: no particle of positive weight");
  if (!(contacts > 0)) throw InvalidArgument("size moments: no contact of positive weight");
  return {cubes_.value() / particles, lengths_.value() / contacts, levers_.value() / contacts,
          radii_.value() / contacts};
}

ContactSizeMoments contact_size_moments(const std::vector<SizeClass>& classes) {
  if (classes.empty()) throw InvalidArgument("size moments: no size class");
  ContactSizeSums sums;
  for (const auto& a : classes) sums.add_particle(a.diameter, a.weight);
  for (const auto& a : classes) {
    for (const auto& b : classes) {
      const double length = (a.diameter + b.diameter) / 2;
      sums.add_contact(a.diameter, b.diameter, a.weight * b.weight * length * length);
    }
  }
  return sums.moments();
}

}  // namespace granmod::theory
