#include "granmod/interop/import.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "granmod/base/errors.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/theory/hertz_mindlin.hpp"

namespace granmod::interop {

dem::Scene scene_from(const ImportedParticles& imported, const SceneChoices& choices) {
  dem::Scene scene;
  scene.cell = imported.cell;
  scene.particles = imported.particles;
  scene.material.elastic = choices.elastic;
  if (choices.density) {
    require_positive("density (kg/m^3)", *choices.density);
    scene.material.density = *choices.density;
  } else if (!imported.density.empty()) {
    const auto [low, high] = std::minmax_element(imported.density.begin(), imported.density.end());
    if (*high - *low > 1e-9 * *high) {
      throw InvalidArgument("densities from " + format_number(*low) + " to " + format_number(*high) +
                            " kg/m^3: granmod's scenes have one grain density; choose one with --density");
    }
    scene.material.density = *low;
  }
  scene.contact.friction = choices.friction;
  dem::validate_scene(scene);
  dem::require_simulable(scene);
  return scene;
}

SpringReport set_springs(dem::Scene& scene, const ImportedContacts& dump) {
  SpringReport report;
  report.entries = dump.contacts.size();
  const auto& p = scene.particles;
  std::unordered_map<std::uint64_t, std::uint32_t> index_of;
  for (std::size_t k = 0; k < p.size(); ++k) index_of[p.id[k]] = static_cast<std::uint32_t>(k);
  auto index = [&](std::uint64_t id, std::size_t line) {
    const auto it = index_of.find(id);
    if (it == index_of.end()) {
      throw InvalidArgument(dump.path + ":" + std::to_string(line) + ": atom id " + std::to_string(id) +
                            " is not in the packing");
    }
    return it->second;
  };
  const auto pair = theory::identical_spheres(scene.material.elastic);
  const bool with_springs = dump.has_forces && scene.contact.friction > 0;
  struct Seen {
    std::size_t line;
    double normal_force;
    dem::Vec3 tangential;
  };
  std::unordered_map<std::uint64_t, Seen> seen;
  double hertz_sum = 0.0, largest_difference = 0.0;
  scene.history.clear();
  for (const auto& c : dump.contacts) {
    const std::uint32_t i = index(c.first_id, c.line), j = index(c.second_id, c.line);
    const dem::Vec3 branch = scene.cell.minimum_image(p.position[j] - p.position[i]);
    const double distance = norm(branch);
    const double overlap = p.radius[i] + p.radius[j] - distance;
    if (!(overlap > 0)) {
      ++report.not_touching;
      continue;
    }
    const std::uint64_t key = (std::uint64_t(std::min(i, j)) << 32) | std::max(i, j);
    const dem::Vec3 normal = (1.0 / distance) * branch;  // from i to j
    dem::Vec3 on_first = c.tangential_on_first.value_or(dem::Vec3{});
    on_first = on_first - dot(on_first, normal) * normal;
    // The same pair seen from j: its force on j is the opposite of that on i.
    const dem::Vec3 as_listed = i < j ? on_first : -1.0 * on_first;
    if (const auto it = seen.find(key); it != seen.end()) {
      const double scale = std::max(norm(as_listed), norm(it->second.tangential)) + c.normal_force.value_or(0.0);
      if (dump.has_forces && (norm(as_listed - it->second.tangential) > 1e-9 * scale ||
                              std::abs(*c.normal_force - it->second.normal_force) > 1e-9 * scale)) {
        throw InvalidArgument(dump.path + ":" + std::to_string(c.line) + ": the pair " + std::to_string(c.first_id) +
                              " " + std::to_string(c.second_id) + " again (first on line " +
                              std::to_string(it->second.line) + "), with other forces");
      }
      ++report.duplicates;
      continue;
    }
    seen.emplace(key, Seen{c.line, c.normal_force.value_or(0.0), as_listed});
    ++report.touching;
    const double hertz = theory::normal_force(theory::with_radii(pair, p.radius[i], p.radius[j]), overlap);
    hertz_sum += hertz;
    if (c.normal_force) largest_difference = std::max(largest_difference, std::abs(*c.normal_force - hertz));
    if (!with_springs) continue;
    // What a scene can hold (validate_scene): refused here, where the dump's line is known.
    const double spring_cap = std::max(scene.contact.friction, 1.0) * hertz * (1 + 1e-9);
    if (!(norm(on_first) <= spring_cap)) {
      throw InvalidArgument(dump.path + ":" + std::to_string(c.line) + ": tangential force " +
                            format_number(norm(on_first)) + " N of the pair " + std::to_string(c.first_id) + " " +
                            std::to_string(c.second_id) + " is above max(mu, 1) x its Hertz force, " +
                            format_number(spring_cap) + " N");
    }
    // The spring is the force `first` exerts on `second` (scene.hpp): -(the force on i).
    scene.history.push_back({i, j, -1.0 * on_first});
    ++report.springs;
    if (norm(on_first) > scene.contact.friction * hertz * (1 + 1e-9)) ++report.beyond_coulomb;
  }
  if (dump.has_forces && report.touching > 0) {
    report.largest_normal_force_difference = largest_difference / (hertz_sum / static_cast<double>(report.touching));
  }
  return report;
}

}  // namespace granmod::interop
