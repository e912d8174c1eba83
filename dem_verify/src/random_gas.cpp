// The preparation's start (prepare.hpp): a random non-overlapping gas, by random sequential
// addition in the order the radii come (largest first from draw_radii: the large spheres find
// room while the cell is empty).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/base/portable_random.hpp"
#include "granmod/dem/prepare.hpp"

namespace granmod::dem {

Scene random_gas(std::size_t particles, double radius, double solid_fraction, std::uint64_t seed) {
  if (particles < 2) throw InvalidArgument("particles must be >= 2, got " + std::to_string(particles));
  require_positive("radius (m)", radius);
  return random_gas(std::vector<double>(particles, radius), solid_fraction, seed);
}

Scene random_gas(const std::vector<double>& radii, double solid_fraction, std::uint64_t seed) {
  const std::size_t particles = radii.size();
  if (particles < 2) throw InvalidArgument("particles must be >= 2, got " + std::to_string(particles));
  for (const double r : radii) require_positive("radius (m)", r);
  require_in_open_interval("initial solid fraction", solid_fraction, 0.0, 0.45, "(0, 0.45)");
  const double largest = *std::max_element(radii.begin(), radii.end());
  const bool identical = std::all_of(radii.begin(), radii.end(), [&](double r) { return r == largest; });
  // Identical spheres' volume as one product: the same cell, to the bit, as ever.
  double sphere_volume =
      identical ? static_cast<double>(particles) * 4.0 / 3.0 * std::numbers::pi * largest * largest * largest : 0.0;
  if (!identical) {
    for (const double r : radii) sphere_volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  const double edge = std::cbrt(sphere_volume / solid_fraction);
  Scene scene;
  scene.cell = Cell::cube(edge);
  scene.particles.resize(particles);
  scene.particles.radius = radii;
  // Grid of bins at least the largest diameter wide: an overlap can only come from the 27 nearby bins.
  const int bins = std::max(1, static_cast<int>(std::floor(edge / (2 * largest))));
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(bins) * bins * bins);
  std::mt19937_64 engine(seed);
  auto bin_of = [&](double c) { return std::min(bins - 1, static_cast<int>(c / edge * bins)); };
  for (std::size_t placed = 0; placed < particles;) {
    const double r = radii[placed];
    std::uint64_t attempts = 0;
    while (true) {
      if (++attempts > 100000) throw InvalidArgument("random gas: no room left for particle " + std::to_string(placed));
      const double x0 = random::uniform(engine, 0.0, edge);
      const double x1 = random::uniform(engine, 0.0, edge);
      const Vec3 x{x0, x1, random::uniform(engine, 0.0, edge)};
      const int b[3] = {bin_of(x.x), bin_of(x.y), bin_of(x.z)};
      bool free = true;
      for (int d0 = -1; d0 <= 1 && free; ++d0)
        for (int d1 = -1; d1 <= 1 && free; ++d1)
          for (int d2 = -1; d2 <= 1 && free; ++d2) {
            const int c0 = (b[0] + d0 + bins) % bins, c1 = (b[1] + d1 + bins) % bins, c2 = (b[2] + d2 + bins) % bins;
            for (std::size_t j : grid[(static_cast<std::size_t>(c0) * bins + c1) * bins + c2]) {
              if (norm(scene.cell.minimum_image(scene.particles.position[j] - x)) < radii[j] + r) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      scene.particles.position[placed] = x;
      grid[(static_cast<std::size_t>(b[0]) * bins + b[1]) * bins + b[2]].push_back(placed);
      ++placed;
      break;
    }
  }
  return scene;
}

}  // namespace granmod::dem
