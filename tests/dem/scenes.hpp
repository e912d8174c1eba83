#pragma once
// Small scenes for the DEM tests.
#include <random>

#include "granmod/dem/scene.hpp"

namespace granmod::test {

inline dem::Scene two_spheres(double radius, double gap, double edge) {
  dem::Scene scene;
  scene.cell = dem::Cell::cube(edge);
  scene.particles.resize(2);
  const double c = edge / 2;
  scene.particles.position[0] = {c - radius - gap / 2, c, c};
  scene.particles.position[1] = {c + radius + gap / 2, c, c};
  scene.particles.radius = {radius, radius};
  return scene;
}

/// Face-centred cubic crystal of n^3 cubic cells (4 n^3 spheres), nearest-neighbour distance
/// `spacing`; overlapping when spacing < 2 radius.
inline dem::Scene fcc(int n, double radius, double spacing) {
  dem::Scene scene;
  const double a = spacing * std::sqrt(2.0);
  scene.cell = dem::Cell::cube(n * a);
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis) {
          scene.particles.position.push_back({(i + b[0] + 0.25) * a, (j + b[1] + 0.25) * a, (k + b[2] + 0.25) * a});
        }
  const std::size_t count = scene.particles.position.size();
  scene.particles.velocity.assign(count, {});
  scene.particles.angular_velocity.assign(count, {});
  scene.particles.radius.assign(count, radius);
  return scene;
}

/// The FCC crystal with every sphere displaced at random by up to `jitter` (m), seeded.
inline dem::Scene jittered_fcc(int n, double radius, double spacing, double jitter, std::uint64_t seed) {
  dem::Scene scene = fcc(n, radius, spacing);
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> uniform(-jitter, jitter);
  for (auto& x : scene.particles.position) x += dem::Vec3{uniform(engine), uniform(engine), uniform(engine)};
  return scene;
}

}  // namespace granmod::test
