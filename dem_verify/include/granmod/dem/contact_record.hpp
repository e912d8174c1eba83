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

/// A scene with its contacts indexed like its particles (from an engine: its snapshot, the
/// particles in the engine's spatial order, and its contacts).
struct MeasuredScene {
  Scene scene;
  std::vector<ContactRecord> contacts;
};

}  // namespace granmod::dem
