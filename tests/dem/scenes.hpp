#pragma once
// Small scenes for the DEM tests.
#include <random>

#include "granmod/dem/scene.hpp"

namespace granmod::test {

inline constexpr double paper_radius = 1e-4;  // the paper's d = 0.2 mm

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

/// Simple cubic crystal of n^3 spheres, nearest-neighbour distance `spacing`, radius
/// `radius` times (1 + u), u uniform in [-radius_jitter, radius_jitter] (seeded; 0: all equal).
inline dem::Scene simple_cubic(int n, double radius, double spacing, double radius_jitter = 0.0,
                               std::uint64_t seed = 1) {
  dem::Scene scene;
  scene.cell = dem::Cell::cube(n * spacing);
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> uniform(-radius_jitter, radius_jitter);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        scene.particles.position.push_back({(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing});
        scene.particles.radius.push_back(radius * (1 + uniform(engine)));
      }
  const std::size_t count = scene.particles.position.size();
  scene.particles.velocity.assign(count, {});
  scene.particles.angular_velocity.assign(count, {});
  return scene;
}

/// A periodic straight chain of n spheres along x (each touching two neighbours), in a cell
/// `width` wide in y and z so that no sphere touches the images across those faces.
inline dem::Scene chain(int n, double radius, double spacing, double width) {
  dem::Scene scene;
  scene.cell = dem::Cell(dem::Mat3::diagonal(n * spacing, width, width));
  for (int i = 0; i < n; ++i) scene.particles.position.push_back({(i + 0.5) * spacing, width / 2, width / 2});
  scene.particles.radius.assign(static_cast<std::size_t>(n), radius);
  scene.particles.velocity.assign(static_cast<std::size_t>(n), {});
  scene.particles.angular_velocity.assign(static_cast<std::size_t>(n), {});
  return scene;
}

}  // namespace granmod::test
