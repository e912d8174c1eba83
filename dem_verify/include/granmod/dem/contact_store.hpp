#pragma once
// The engine's per-pair state (engine.hpp): the Verlet pairs and what each pair carries from
// one force evaluation to the next, the tangential spring above all (SPEC 1: the history of a
// contact, reset when it opens). Data only; the engine writes it, its measures read it.
#include <vector>

#include "granmod/dem/pair_list.hpp"
#include "granmod/dem/vec3.hpp"

namespace granmod::dem {

struct ContactStore {
  PairList pairs;
  // Per pair, in pair order: the force on `second` by `first` (N), its Hertz part (N), the
  // overlap (m; 0 for a pair apart) and the tangential spring (N).
  std::vector<Vec3> force, tangential;
  std::vector<double> normal, overlap;
};

}  // namespace granmod::dem
