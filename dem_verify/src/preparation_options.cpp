#include "granmod/dem/preparation_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "granmod/base/limits.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/theory/force_average.hpp"
#include "granmod/theory/hertz_mindlin.hpp"
#include "granmod/theory/prediction.hpp"

namespace granmod::dem {

PreparationOptionError::PreparationOptionError(std::string option_name, std::string requirement_text,
                                               std::string value_text)
    : InvalidArgument(option_name + ": " + requirement_text + ", got " + value_text),
      option(std::move(option_name)),
      requirement(std::move(requirement_text)),
      value(std::move(value_text)) {}

double minimiser_step_limit(const theory::Material& material, double pressure) {
  const auto packing = theory::PackingState::counting_every_particle(6.0, 0.64);
  const auto pair = theory::identical_spheres(material);
  return minimiser_step_in_overlaps *
         theory::overlap_for_normal_force(pair, theory::mean_normal_force(packing, material.diameter(), pressure));
}

std::size_t smallest_packing_of(const SizeDistribution& sizes) {
  const double reach = largest_diameter(sizes) + EngineOptions{}.skin_fraction * mean_diameter(sizes);
  const double sphere_volume = std::numbers::pi / 6 * mean_cubed_diameter(sizes);
  const double fewest = 0.74 * std::pow(2 * reach, 3) / sphere_volume;
  return std::max(smallest_packing, static_cast<std::size_t>(std::floor(fewest)) + 1);
}

SizeDistribution sizes_in_use(const PreparationOptions& options) {
  if (!options.start) return options.sizes;
  SizeDistribution listed;
  listed.kind = SizeKind::listed;
  listed.listed_radii = options.start->particles.radius;
  return listed;
}

bool relaxes_with_equal_masses(const PreparationOptions& options) {
  const SizeDistribution sizes = sizes_in_use(options);
  return smallest_diameter(sizes) != largest_diameter(sizes);
}

theory::Material mean_sphere(const PreparationOptions& options) {
  const theory::Material& elastic = options.material.elastic;
  return theory::Material(elastic.shear_modulus(), elastic.poisson_ratio(), mean_diameter(sizes_in_use(options)));
}

double largest_preparation_pressure(const PreparationOptions& options) {
  const SizeDistribution sizes = sizes_in_use(options);
  const double small = smallest_diameter(sizes) / 2;  // radius, m
  require_positive("radius (m)", small);
  const EngineOptions engine;
  const auto pair = theory::with_radii(theory::identical_spheres(options.material.elastic), small, small);
  const double force =
      theory::normal_force(pair, largest_mean_overlap_share * engine.overlap_limit_fraction * 2 * small);
  const auto packing = theory::PackingState::counting_every_particle(6.0, 0.64);
  return force / theory::mean_normal_force(packing, mean_diameter(sizes), 1.0);  // Pbar is linear in p0
}

std::string preparation_pressure_range(const PreparationOptions& options) {
  // Four significant digits, rounded towards zero: the bound shown is one the user can pass.
  const double largest = largest_preparation_pressure(options);
  const double unit = std::pow(10.0, std::floor(std::log10(largest)) - 3);
  char shown[32];
  std::snprintf(shown, sizeof shown, "%.4g", std::floor(largest / unit) * unit);
  return std::string("(0, ") + shown + "]";
}

namespace {

void require_whole(const char* option, double value, double low, double high) {
  if (!(value >= low && value <= high)) {
    throw PreparationOptionError(option, "must be in [" + format_number(low) + ", " + format_number(high) + "]",
                                 format_number(value));
  }
}

void require_open(const char* option, double value, double low, double high) {
  if (!(value > low && value < high)) {
    throw PreparationOptionError(option, "must be in (" + format_number(low) + ", " + format_number(high) + ")",
                                 format_number(value));
  }
}

}  // namespace

void validate_preparation_options(const PreparationOptions& o) {
  require_whole("n", static_cast<double>(o.particles), static_cast<double>(smallest_packing),
                static_cast<double>(largest_packing));
  if (o.start) {
    validate_scene(*o.start);
    if (o.start->particles.size() != o.particles) {
      throw InvalidArgument("the packing to start from has " + std::to_string(o.start->particles.size()) +
                            " particles, not " + std::to_string(o.particles));
    }
  } else {
    if (const auto error = size_field_error(o.sizes, o.particles))
      throw PreparationOptionError(error->field, error->requirement, error->value);
    if (const std::size_t fewest = smallest_packing_of(o.sizes); o.particles < fewest) {
      throw PreparationOptionError("n",
                                   "must be at least " + std::to_string(fewest) +
                                       " for these sizes (fewer do not fill a periodic cell twice the largest "
                                       "pair's reach)",
                                   std::to_string(o.particles));
    }
  }
  require_positive("grain density (kg/m^3)", o.material.density);
  if (const double largest = largest_preparation_pressure(o); !(o.pressure > 0 && o.pressure <= largest)) {
    throw PreparationOptionError("p0",
                                 "must be in " + preparation_pressure_range(o) +
                                     " Pa (above, the mean Hertz overlap of these spheres passes " +
                                     format_number(largest_mean_overlap_share) + " of the blow-up limit, " +
                                     format_number(100 * EngineOptions{}.overlap_limit_fraction) + " % of R_i + R_j)",
                                 format_number(o.pressure));
  }
  {
    ContactParameters contact;  // the friction is checked as every scene's is (scene.hpp)
    contact.friction = o.preparation_friction;
    try {
      validate_contact_parameters(contact);
    } catch (const InvalidArgument&) {
      throw PreparationOptionError("mu_prep", "must be in [0, 100]", format_number(o.preparation_friction));
    }
  }
  if (!o.start) require_open("phi0", o.initial_solid_fraction, 0.0, 0.45);
  require_whole("threads", o.threads, 1, limits::largest_thread_count);
  require_open("pressure_tolerance", o.tolerances.pressure, 0.0, 1.0);
  require_open("deviatoric_tolerance", o.tolerances.deviatoric, 0.0, 1.0);
  require_open("unbalanced_tolerance", o.tolerances.unbalanced, 0.0, 1.0);
  require_whole("max_steps", static_cast<double>(o.max_steps), 1, 1e15);
  if (!(o.fire_max_step_fraction > 0 && o.fire_max_step_fraction <= 1)) {
    throw PreparationOptionError("fire_max_step_fraction", "must be in (0, 1]",
                                 format_number(o.fire_max_step_fraction));
  }
  require_whole("max_servo_iterations", o.max_servo_iterations, 1, 1e9);
  require_whole("stress_controlled_stretch", static_cast<double>(o.stress_controlled_stretch), 1, 1e15);
}

}  // namespace granmod::dem
