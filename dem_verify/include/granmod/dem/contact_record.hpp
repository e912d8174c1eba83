#pragma once
// One contact as measured: the record the engine reports, stats/ reads and the packing file
// stores; and a scene with its measured contacts, what a packing file records.
#include <cstdint>
#include <vector>

#include "granmod/dem/scene.hpp"
#include "granmod/dem/vec3.hpp"

namespace granmod::dem {

struct ContactRecord {
  std::uint32_t first;
  std::uint32_t second;
  Vec3 branch;            // x_second - x_first (nearest image), m
  double overlap;         // m
  double normal_force;    // elastic Hertz part, N
  Vec3 force;             // total force on `second` by `first`, N
  Vec3 tangential_force;  // spring state (history), N
};

/// Contacts as columns, one array per field: what files and bindings write.
struct ContactColumns {
  std::vector<std::uint32_t> first, second;
  std::vector<Vec3> branch, force, tangential_force;
  std::vector<double> overlap, normal_force;

  explicit ContactColumns(const std::vector<ContactRecord>& contacts) {
    for (const auto& c : contacts) {
      first.push_back(c.first);
      second.push_back(c.second);
      branch.push_back(c.branch);
      force.push_back(c.force);
      tangential_force.push_back(c.tangential_force);
      overlap.push_back(c.overlap);
      normal_force.push_back(c.normal_force);
    }
  }
};

/// A scene with its contacts indexed like its particles (from an engine: its snapshot, the
/// particles in the engine's spatial order, and its contacts).
struct MeasuredScene {
  Scene scene;
  std::vector<ContactRecord> contacts;
};

}  // namespace granmod::dem
